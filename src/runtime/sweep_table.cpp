#include "visnav/runtime/sweep_table.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "visnav/core/error.hpp"
#include "visnav/io/json_io.hpp"
#include "visnav/runtime/scenario.hpp"

namespace visnav::runtime {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kProfiles[] = {"clean", "faults"};

json read_json(const std::string& path) {
  std::ifstream in(path);
  require(static_cast<bool>(in), "{}: cannot be read", path);
  try {
    return json::parse(in);
  } catch (const std::exception& e) {
    fail("{}: malformed JSON ({})", path, e.what());
  }
}

/// "x -0.3..1.7 m, y -1..1 m, heading -10..10 deg facing (3, 0)" from a sweep's `domain` record;
/// a fixed start (the stereo systems vary the world by seed) is its pose and the domain's `why`.
std::string domain_text(const json& d) {
  if (!d.is_object()) return "";
  auto fixed = [](const json& r) { return r[0].get<double>() == r[1].get<double>(); };
  if (fixed(d["x"]) && fixed(d["y"]) && fixed(d["theta_deg"]))
    return fmt::format("start fixed at ({:g} m, {:g} m, {:g} deg): {}", d["x"][0].get<double>(),
                       d["y"][0].get<double>(), d["theta_deg"][0].get<double>(),
                       d.value("why", std::string("the same start every run")));
  auto range = [](const json& r) {
    return fmt::format("{:g}..{:g}", r[0].get<double>(), r[1].get<double>());
  };
  std::string s = fmt::format("x {} m, y {} m, heading {} deg", range(d["x"]), range(d["y"]),
                              range(d["theta_deg"]));
  if (d.contains("face") && d["face"].is_array())
    s += fmt::format(" facing ({:g}, {:g})", d["face"][0].get<double>(),
                     d["face"][1].get<double>());
  return s;
}

/// "median / p90" of each numeric check of a summary, e.g. "position_error_m 0.012 / 0.031".
std::string checks_text(const json& summary) {
  std::vector<std::string> parts;
  if (summary.contains("checks") && summary["checks"].is_object())
    for (const auto& [name, c] : summary["checks"].items()) {
      const json& q = c["values"];
      if (!q.is_object()) continue;
      parts.push_back(fmt::format("{} {:.3g} / {:.3g}", name, q["median"].get<double>(),
                                  q["p90"].get<double>()));
    }
  std::string s;
  for (const auto& p : parts) s += (s.empty() ? "" : ", ") + p;
  return s;
}

std::string rate_text(const json& s) {
  if (!s.is_object()) return "not run | | ";
  const json& ci = s["wilson95"];
  return fmt::format("{} | {}/{} = {:.1f} % | {:.1f}-{:.1f} %", s["runs"].get<int>(),
                     s["successes"].get<int>(), s["runs"].get<int>(),
                     100.0 * s["success_rate"].get<double>(), 100.0 * ci[0].get<double>(),
                     100.0 * ci[1].get<double>());
}

}  // namespace

std::vector<std::string> swept_scenarios() {
  std::vector<std::string> names;
  for (const auto& [name, text] : builtin_scenarios())
    if (load_scenario(name, {}).sweep.has_domain) names.push_back(name);
  return names;
}

json run_sweep_table(const std::string& dir, const SweepTableOptions& o) {
  require(o.clean || o.faults, "sweep --all: neither the clean nor the fault sweeps are asked for");
  require(o.fault_starts >= 0, "--fault-starts must be >= 0, got {}", o.fault_starts);
  const std::vector<std::string> scenarios = o.scenarios.empty() ? swept_scenarios() : o.scenarios;
  // Every scenario (and the fault profile) is checked before the first run.
  SweepOptions faulty = o.sweep;
  faulty.faults = kFaultProfile;
  for (const auto& name : scenarios) {
    load_scenario(name, o.sweep.run_overrides());
    if (o.faults) load_scenario(name, faulty.run_overrides());
  }
  for (const auto& name : scenarios) {
    const int clean_starts = o.sweep.starts != 0 ? o.sweep.starts
                                                 : load_scenario(name, o.sweep.overrides).sweep.starts;
    for (const char* profile : kProfiles) {
      const bool faulty = std::string(profile) == "faults";
      if (faulty ? !o.faults : !o.clean) continue;
      SweepOptions so = o.sweep;
      if (faulty) {
        so.faults = kFaultProfile;
        so.starts = o.fault_starts > 0 ? o.fault_starts : std::max(1, clean_starts / 2);
      } else {
        so.starts = clean_starts;
      }
      std::string folder = fmt::format("{}/{}/{}", dir, name, profile);
      so.shared_dir = folder;
      const SweepResult r = run_sweep(name, so);
      // An interrupted sweep does not replace a whole one already there: it goes beside it.
      std::error_code ec;
      if (r.sweep.value("interrupted", false) && fs::is_regular_file(folder + "/summary.json", ec))
        folder += ".interrupted";
      write_sweep(folder, r);
      if (o.on_sweep) o.on_sweep(name, profile, r.summary);
      if (r.sweep.value("interrupted", false)) return write_sweep_table(dir);
    }
  }
  return write_sweep_table(dir);
}

json merge_sweep_tables(const std::vector<std::string>& dirs, const std::string& out,
                        bool* complete) {
  require(!dirs.empty(), "sweep merge --all: give the shard folders");
  std::vector<std::string> scenarios;
  for (const auto& d : dirs) {
    const json t = read_json(d + "/table.json");
    for (const auto& row : t["rows"]) {
      const std::string name = row["scenario"].get<std::string>();
      if (std::find(scenarios.begin(), scenarios.end(), name) == scenarios.end())
        scenarios.push_back(name);
    }
  }
  bool all = true;
  for (const auto& name : scenarios)
    for (const char* profile : kProfiles) {
      std::vector<std::string> parts;
      for (const auto& d : dirs) {
        const std::string p = fmt::format("{}/{}/{}", d, name, profile);
        std::error_code ec;
        if (fs::is_regular_file(p + "/summary.json", ec)) parts.push_back(p);
      }
      if (parts.empty()) continue;
      bool whole = false;
      write_sweep(fmt::format("{}/{}/{}", out, name, profile), merge_sweeps(parts, &whole));
      all = all && whole;
    }
  if (complete) *complete = all;
  return write_sweep_table(out);
}

json write_sweep_table(const std::string& dir) {
  // The folders' scenarios: the built-in swept ones in their order, then any other by name.
  std::vector<std::string> found, scenarios;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.is_directory()) found.push_back(e.path().filename().string());
  std::sort(found.begin(), found.end());
  for (const auto& name : swept_scenarios())
    if (std::find(found.begin(), found.end(), name) != found.end()) scenarios.push_back(name);
  for (const auto& name : found)
    if (std::find(scenarios.begin(), scenarios.end(), name) == scenarios.end())
      scenarios.push_back(name);
  json rows = json::array();
  for (const auto& name : scenarios) {
    json row = {{"scenario", name}};
    for (const char* profile : kProfiles) {
      const std::string path = fmt::format("{}/{}/{}/summary.json", dir, name, profile);
      std::error_code ec;
      row[profile] = fs::is_regular_file(path, ec) ? read_json(path) : json(nullptr);
    }
    const json& any = row["clean"].is_object() ? row["clean"] : row["faults"];
    if (!any.is_object()) continue;
    const json& sweep = any["sweep"];
    row["system"] = sweep.value("system", std::string());
    row["domain"] = sweep.value("start_domain", json(nullptr));
    rows.push_back(std::move(row));
  }
  json table = {{"rows", rows}};
  io::write_json_file(dir + "/table.json", table);
  std::ofstream md(dir + "/table.md");
  md << sweep_table_markdown(table);
  require(static_cast<bool>(md), "{}/table.md: cannot be written", dir);
  return table;
}

std::string sweep_table_markdown(const json& table) {
  std::string s =
      "| system | scenario | start domain | N | success | Wilson 95 % | median / p90 of the "
      "checks | faults: N | success | Wilson 95 % |\n"
      "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& row : table["rows"]) {
    const json& clean = row["clean"];
    s += fmt::format("| {} | `{}` | {} | {} | {} | {} |\n", row.value("system", std::string()),
                     row["scenario"].get<std::string>(), domain_text(row["domain"]),
                     rate_text(clean), clean.is_object() ? checks_text(clean) : "",
                     rate_text(row["faults"]));
  }
  return s;
}

}  // namespace visnav::runtime
