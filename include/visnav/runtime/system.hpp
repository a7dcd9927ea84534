#pragma once
// The system registry. Every system (IBVS colour, epipolar homing, stereo mapping, ...) is
// described once by a SystemInfo: its name, a one-line description, its docs page, the strict
// parser of its scenario sections, its simulated pipeline and, for systems that can drive a real
// robot, the factory of its perception and controller on real frames. `systems()` in
// systems/systems.cpp is the one list; nothing else names systems.
//
// The list is explicit rather than built by static self-registration because the modules are
// static libraries: an object file whose only job is to register itself is dropped by the linker
// when nothing references it (in the CLI, the Python module and an installed consumer alike).
#include <any>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "visnav/control/controller.hpp"
#include "visnav/runtime/scenario.hpp"
#include "visnav/vision/observation.hpp"

namespace visnav::runtime {

class Pipeline;

/// Perception and controller of one system, ready for the loop.
struct SystemParts {
  std::unique_ptr<vision::Perception> perception;
  std::unique_ptr<control::Controller> controller;
  /// Desired image points, drawn on the camera view (may be empty).
  std::vector<Eigen::Vector2d> desired_pixels;
};

struct SystemInfo {
  std::string name;         ///< the value of `system:` in a scenario
  std::string description;  ///< one line, for `visnav systems`
  std::string docs;         ///< its method note, e.g. "docs/ibvs-colour.md"
  /// Parses the system's own scenario sections (`perception`, `controller`) strictly, after the
  /// common ones; the result is kept in Scenario::config. Throws visnav::Error on bad input.
  std::function<std::any(const Scenario&)> parse;
  /// The JSON Schema of those sections, {"perception": {...}, "controller": {...}}, from the
  /// tables the parser reads them with (scenario_schema, `visnav schema`).
  std::function<nlohmann::ordered_json()> schema;
  /// The system's success limits where the scenario's `success:` section gives none (e.g.
  /// epipolar homing: the paper's 10 cm).
  SuccessLimits success;
  /// The simulated pipeline (world, simulated devices, the system's parts).
  std::function<std::unique_ptr<Pipeline>(const Scenario&)> simulate;
  /// What every start of a sweep shares, done once per sweep (empty: nothing): given the
  /// scenario as the sweep's runs get it before their start, writes what they share into `dir`
  /// and returns the overrides that hand it to each run. The visual map: its exploration, the
  /// map a user builds once and then drives in from anywhere (`perception.map=DIR/map.yml`).
  std::function<std::vector<std::string>(const Scenario&, const std::string& dir)> share;
  /// Perception and controller on real frames (`visnav drive`), from the scenario (whose camera
  /// section holds the calibration of the undistorted frames) and the goal image taken by the
  /// user (may be empty for systems without one). A system's simulated pipeline builds its parts
  /// with the same code, so simulation and hardware run the same perception and control.
  /// Empty for a simulation-only system.
  std::function<SystemParts(const Scenario&, const cv::Mat& goal_image)> drive;
};

/// Every registered system, in the order `visnav systems` lists them.
const std::vector<SystemInfo>& systems();
/// The system called `name`; visnav::Error listing the known ones otherwise (`where` prefixes it).
const SystemInfo& find_system(const std::string& name, const std::string& where = "");

/// What `visnav systems --json` and visnav.systems() list, in systems() order: each system's
/// name, description, docs, drive (it can drive a real robot) and builtin_scenarios (how many).
nlohmann::json systems_json();
/// What `visnav scenarios --json` and visnav.scenarios() list, in builtin_scenarios() order:
/// each built-in scenario's name, system and description.
nlohmann::json builtin_scenarios_json();

/// The parsed config of a scenario's system (Scenario::config), as the system's own type.
template <class Config>
const Config& system_config(const Scenario& scenario) {
  const Config* c = std::any_cast<Config>(&scenario.config);
  if (!c)
    throw std::logic_error("scenario '" + scenario.name + "' holds no config of system '" +
                           scenario.system + "'");
  return *c;
}

}  // namespace visnav::runtime
