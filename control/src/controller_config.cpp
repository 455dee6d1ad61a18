#include "pointguard/control/controller_config.h"

#include <charconv>
#include <cmath>
#include <stdexcept>
#include <type_traits>

namespace pointguard::control {
namespace {

// The shortest text that reads back as x (0.1, not 0.10000000000000001).
std::string Num(double x) {
  char buffer[32];
  const auto [end, error] = std::to_chars(buffer, buffer + sizeof(buffer), x);
  return error == std::errc() ? std::string(buffer, end) : std::string("?");
}

template <typename T>
constexpr bool kIsNumber = std::is_same_v<std::remove_cvref_t<T>, double>;
template <typename T>
constexpr bool kIsSwitch = std::is_same_v<std::remove_cvref_t<T>, bool>;

// The message of a field that breaks its rule, or "" when it keeps it.
std::string Broken(const ControllerConfig& c, FieldRule rule, double v) {
  switch (rule) {
    case FieldRule::kNone: return "";
    case FieldRule::kPositive: return v > 0.0 ? "" : "must be positive";
    case FieldRule::kNonNegative: return v >= 0.0 ? "" : "must not be negative";
    case FieldRule::kPeriod: return v >= 1e-4 && v <= 0.05 ? "" : "s is not in [0.0001, 0.05]";
    case FieldRule::kYellowZone:
      if (!(v > c.d_b)) return "must exceed d_b (" + Num(c.d_b) + ")";
      return v <= 0.5 ? "" : "m: a yellow zone wider than 0.5 m would make the whole body one zone";
    case FieldRule::kAtLeastDa: return v >= c.d_a ? "" : "must be at least d_a (" + Num(c.d_a) + ")";
    case FieldRule::kBelowDb: return v >= 0.0 && v < c.d_b ? "" : "must be in [0, d_b)";
    case FieldRule::kFraction: return v > 0.0 && v <= 1.0 ? "" : "must be in (0, 1]";
  }
  return "";
}

}  // namespace

const char* AvoidanceModeName(AvoidanceMode mode) {
  switch (mode) {
    case AvoidanceMode::kPaper: return "paper";
    case AvoidanceMode::kMultiPair: return "multi-pair";
    case AvoidanceMode::kQp: return "qp";
  }
  return "multi-pair";
}

bool ParseAvoidanceMode(std::string_view text, AvoidanceMode& mode) {
  if (text == "paper") {
    mode = AvoidanceMode::kPaper;
  } else if (text == "multi-pair") {
    mode = AvoidanceMode::kMultiPair;
  } else if (text == "qp") {
    mode = AvoidanceMode::kQp;
  } else {
    return false;
  }
  return true;
}

bool ControllerConfig::Set(std::string_view name, double value) {
  bool found = false;
  VisitFields(*this, [&](const char* field, auto& member, const FieldSpec&) {
    if (found || name != field) return;
    if constexpr (kIsNumber<decltype(member)>) {
      member = value;
      found = true;
    } else if constexpr (kIsSwitch<decltype(member)>) {
      member = value != 0.0;
      found = true;
    }
  });
  return found;
}

ControllerConfig ControllerConfig::FromModel(const RobotModel& model) {
  ControllerConfig config;
  config.d_a = model.parameters().d_a;
  config.d_b = model.parameters().d_b;
  config.k = model.parameters().k;
  // The names of the model's hands and camera, for callers that look the points up.
  const auto point_name = [&](int point) { return point < 0 ? std::string() : model.points()[static_cast<size_t>(point)].name; };
  if (model.end_effectors().size() >= 2) {
    config.right_tip = point_name(model.end_effectors()[0].tip_point);
    config.left_tip = point_name(model.end_effectors()[1].tip_point);
  }
  config.camera = point_name(model.camera().point);
  config.optical_axis_L = model.camera().optical_axis_L;
  for (const auto& [name, value] : model.parameters().gains) {
    if (!config.Set(name, value)) {
      // The switches first, then the numbers, as the list has always been printed.
      std::string switches, numbers;
      VisitFields(config, [&](const char* field, const auto& member, const FieldSpec&) {
        if constexpr (kIsSwitch<decltype(member)>) switches += (switches.empty() ? "" : ", ") + std::string(field);
        if constexpr (kIsNumber<decltype(member)>) numbers += ", " + std::string(field);
      });
      throw ModelError("parameters.gains." + name + ": unknown gain (known: " + switches + numbers + ")");
    }
  }
  config.Validate();
  return config;
}

void ControllerConfig::Validate() const {
  auto fail = [](const char* field, double value, const std::string& what) {
    throw std::invalid_argument(std::string("controller config: ") + field + ": " + Num(value) + " " + what);
  };
  VisitFields(*this, [&](const char* field, const auto& member, const FieldSpec&) {
    if constexpr (kIsNumber<decltype(member)>) {
      if (!std::isfinite(member)) fail(field, member, "is not finite");
    }
  });
  VisitFields(*this, [&](const char* field, const auto& member, const FieldSpec& spec) {
    if constexpr (kIsNumber<decltype(member)>) {
      if (const std::string what = Broken(*this, spec.rule, member); !what.empty()) fail(field, member, what);
    }
  });
  if (!optical_axis_L.allFinite() || optical_axis_L.norm() < 1e-9) {
    throw std::invalid_argument("controller config: optical_axis_L must be a finite non-zero vector");
  }
}

}  // namespace pointguard::control
