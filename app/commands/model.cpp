// `pointguard model check --model ROBOT.yaml --out DIR`: what the importer made of a robot.
#include <iostream>
#include <memory>
#include <string>

#include "pointguard/app/command.h"
#include "pointguard/app/model/model_check.h"

namespace {

const bool kModelRegistered = pointguard::app::RegisterCommand(
    "model", "inspect a robot model: `model check --model ROBOT.yaml --out DIR`", [](CLI::App& cmd) {
      cmd.require_subcommand(1);
      CLI::App* check = cmd.add_subcommand(
          "check",
          "import a robot file (URDF + SRDF) or a native model YAML; write DIR/model.json (dof, segments, "
          "primitives, pairs, pairs_skipped, rest_min_distance_m, fit) and DIR/model.png (front and side views)");
      auto opts = std::make_shared<pointguard::app::ModelCheckOptions>();
      check->add_option("--model", opts->model, "robot file (urdf: ...) or native model YAML")->required();
      check->add_option("--out", opts->out, "output directory")->required();
      check->add_flag("!--no-image", opts->image, "skip model.png");
      return [opts] {
        const nlohmann::json j = pointguard::app::RunModelCheck(*opts);
        std::cout << "model " << j["name"].get<std::string>() << ": dof " << j["dof"] << ", segments " << j["segments"]
                  << ", primitives " << j["primitives"] << ", pairs " << j["pairs"] << ", rest_min_distance_m "
                  << j["rest_min_distance_m"] << ", fits enclosing all vertices " << j["fits_enclosing"] << "/"
                  << j["fit"].size() << ", median volume ratio " << j["median_volume_ratio"] << ", controller "
                  << (j["controller"]["constructs"].get<bool>() ? "ok" : "fails") << "\n"
                  << (opts->out / "model.json").string() << "\n";
        for (const auto& w : j["warnings"]) std::cerr << "warning: " << w.get<std::string>() << "\n";
        return 0;
      };
    });

}  // namespace
