#include "pointguard/robot_model/srdf.h"

#include <tinyxml2.h>

#include <sstream>

#include "pointguard/robot_model/robot_file.h"

namespace pointguard::robot_model {

Srdf ReadSrdf(const std::filesystem::path& file) {
  Srdf srdf;
  srdf.file = file;
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(file.string().c_str()) != tinyxml2::XML_SUCCESS) {
    throw RobotFileError(file.string() + ": cannot read the SRDF (" + std::string(doc.ErrorStr()) + ")");
  }
  const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  if (robot == nullptr) throw RobotFileError(file.string() + ": not an SRDF (no <robot> element)");
  auto where = [&](const tinyxml2::XMLElement* e) { return file.string() + ":" + std::to_string(e->GetLineNum()) + ": "; };
  for (const auto* e = robot->FirstChildElement("disable_collisions"); e != nullptr;
       e = e->NextSiblingElement("disable_collisions")) {
    const char* a = e->Attribute("link1");
    const char* b = e->Attribute("link2");
    if (a == nullptr || b == nullptr) throw RobotFileError(where(e) + "disable_collisions: needs link1 and link2");
    srdf.disabled.emplace_back(a, b);
  }
  for (const auto* e = robot->FirstChildElement("group_state"); e != nullptr; e = e->NextSiblingElement("group_state")) {
    const char* name = e->Attribute("name");
    if (name == nullptr) throw RobotFileError(where(e) + "group_state: needs a name");
    auto& joints = srdf.group_states[name];
    for (const auto* j = e->FirstChildElement("joint"); j != nullptr; j = j->NextSiblingElement("joint")) {
      const char* joint = j->Attribute("name");
      const char* value = j->Attribute("value");
      if (joint == nullptr || value == nullptr) {
        throw RobotFileError(where(j) + "group_state '" + name + "': a joint needs a name and a value");
      }
      std::istringstream in(value);
      std::vector<double> values;
      double x = 0.0;
      while (in >> x) values.push_back(x);
      if (values.empty() || !in.eof()) {
        throw RobotFileError(where(j) + "group_state '" + name + "'.joint '" + joint + "': value '" + value +
                             "' is not a list of numbers");
      }
      joints[joint] = values;
    }
  }
  return srdf;
}

}  // namespace pointguard::robot_model
