#include "visnav/runtime/sweep.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <regex>
#include <thread>
#include <unistd.h>

#include "visnav/core/error.hpp"
#include "visnav/core/rng.hpp"
#include "visnav/core/stats.hpp"
#include "visnav/io/json_io.hpp"
#include "visnav/io/svg_plot.hpp"
#include "visnav/runtime/run_scenario.hpp"
#include "visnav/runtime/runner.hpp"
#include "visnav/runtime/scenario.hpp"
#include "visnav/runtime/system.hpp"
#include "visnav/sim/faults.hpp"

namespace visnav::runtime {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

double number(const json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>()
                                               : std::numeric_limits<double>::quiet_NaN();
}

json quantiles(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return nullptr;
  return {{"median", percentile(v, 50)}, {"p90", percentile(v, 90)}, {"max", percentile(v, 100)}};
}

json run_one(const std::string& scenario, const SweepStart& start,
             const std::vector<std::string>& base,
             const std::function<json(const Scenario&)>& run) {
  json r = {{"index", start.index},
            {"start",
             {{"x", start.pose.x},
              {"y", start.pose.y},
              {"theta_deg", geometry::rad2deg(start.pose.theta)}}},
            {"seed", start.seed},
            {"overrides", start.overrides(base)}};
  try {
    std::vector<std::string> o = start.overrides(base);
    o.push_back("run.video=false");
    const Scenario s = load_scenario(scenario, o);
    RunScenarioOptions ro;
    ro.write_outputs = false;
    const json m = run ? run(s) : run_scenario(s, ro).metrics;
    r["success"] = m["success"];
    r["status"] = m["status"];
    r["reason"] = m["reason"];
    r["position_error_m"] = m["final"]["position_error_m"];
    r["heading_error_deg"] = m["final"]["heading_error_deg"];
    r["feature_error_px"] = m["final"]["feature_error_px"];
    r["steps"] = m["steps"];
    r["sim_time_s"] = m["sim_time_s"];
    r["frame_ms_median"] = m["timing"]["frame_ms_median"];
    r["checks"] = m["checks"];
    // The field-of-view systems' own measure of success: features outside the semi-aperture.
    if (m.contains("fov") && m["fov"].contains("violations"))
      r["fov_violations"] = m["fov"]["violations"];
  } catch (const std::exception& e) {
    r["success"] = false;
    r["status"] = "error";
    r["reason"] = std::string("error: ") + e.what();
  }
  return r;
}

}  // namespace

SweepDomain parse_sweep_domain(const std::string& text) {
  static const std::regex re(R"(^\s*([^:,]+):([^:,]+),([^:,]+):([^:,]+),([^:,]+):([^:,]+)\s*$)");
  std::smatch m;
  require(std::regex_match(text, m, re),
          "--domain '{}': expected x0:x1,y0:y1,th0:th1 (metres, metres, degrees)", text);
  double v[6];
  for (int i = 0; i < 6; ++i) {
    try {
      std::size_t used = 0;
      v[i] = std::stod(m[i + 1].str(), &used);
      require(used == m[i + 1].str().size(), "");
    } catch (const std::exception&) {
      fail("--domain '{}': '{}' is not a number", text, m[i + 1].str());
    }
    require(std::isfinite(v[i]), "--domain '{}': values must be finite", text);
  }
  require(v[0] <= v[1] && v[2] <= v[3] && v[4] <= v[5],
          "--domain '{}': each range must be lo:hi with lo <= hi", text);
  return {v[0], v[1], v[2], v[3], v[4], v[5]};
}

std::vector<std::string> SweepStart::overrides(const std::vector<std::string>& base) const {
  std::vector<std::string> o = base;
  o.push_back(fmt::format("robot.start.x={:.17g}", pose.x));
  o.push_back(fmt::format("robot.start.y={:.17g}", pose.y));
  o.push_back(fmt::format("robot.start.theta_deg={:.17g}", geometry::rad2deg(pose.theta)));
  o.push_back(fmt::format("run.seed={}", seed));
  return o;
}

std::vector<std::string> SweepOptions::run_overrides() const {
  std::vector<std::string> o = overrides;
  if (faults.empty()) return o;
  const auto& profiles = sim::fault_profiles();
  if (std::none_of(profiles.begin(), profiles.end(),
                   [&](const auto& p) { return p.first == faults; })) {
    std::vector<std::string> names;
    for (const auto& p : profiles) names.push_back(p.first);
    fail("--faults '{}' is not one of: {}", faults, fmt::join(names, ", "));
  }
  // First: the --set keys override the profile's values whatever their order (the `faults:`
  // section reads `profile` before its other keys).
  o.insert(o.begin(), fmt::format("faults.profile={}", faults));
  return o;
}

namespace {

/// The domain the starts are drawn from: --domain, else the scenario's `sweep:`, else its start
/// +-1 m, +-10 deg.
SweepDomain effective_domain(const Scenario& base, const SweepOptions& o) {
  if (o.domain) return *o.domain;
  if (base.sweep.has_domain) {
    const SweepDefaults& s = base.sweep;
    return {s.x[0], s.x[1], s.y[0], s.y[1], s.theta_deg[0], s.theta_deg[1]};
  }
  const double th = geometry::rad2deg(base.start.theta);
  return {base.start.x - 1, base.start.x + 1, base.start.y - 1, base.start.y + 1, th - 10, th + 10};
}

/// The sweep record's `start_domain`: ranges, the point headings face (or null) and why.
json start_domain_record(const Scenario& base, const SweepOptions& o) {
  const SweepDomain d = effective_domain(base, o);
  const bool facing = !o.domain && base.sweep.facing;
  return {{"x", {d.x0, d.x1}},
          {"y", {d.y0, d.y1}},
          {"theta_deg", {d.th0_deg, d.th1_deg}},
          {"face", facing ? json(base.sweep.face) : json(nullptr)},
          {"why", o.domain ? std::string("--domain") : base.sweep.why}};
}

}  // namespace

std::vector<SweepStart> sweep_starts(const std::string& scenario, const SweepOptions& o) {
  const Scenario base = load_scenario(scenario, o.run_overrides());
  const SweepDomain d = effective_domain(base, o);
  std::vector<geometry::Pose2> poses;
  if (o.grid) {
    const auto [nx, ny, nt] = *o.grid;
    require(nx >= 1 && ny >= 1 && nt >= 1 && nx * ny * nt <= 10'000'000,
            "--grid must be three counts >= 1 (at most 1e7 starts)");
    auto centre = [](double lo, double hi, int i, int n) { return lo + (hi - lo) * (i + 0.5) / n; };
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < ny; ++j)
        for (int k = 0; k < nt; ++k)
          poses.push_back({centre(d.x0, d.x1, i, nx), centre(d.y0, d.y1, j, ny),
                           geometry::deg2rad(centre(d.th0_deg, d.th1_deg, k, nt))});
  } else {
    const int n = o.starts != 0 ? o.starts : base.sweep.starts;
    require(n >= 1 && n <= 10'000'000, "--starts must be 1..1e7, got {}", n);
    Rng rng(o.seed);
    for (int i = 0; i < n; ++i) {
      const double x = rng.uniform(d.x0, d.x1), y = rng.uniform(d.y0, d.y1);
      poses.push_back({x, y, geometry::deg2rad(rng.uniform(d.th0_deg, d.th1_deg))});
    }
  }
  if (!o.domain && base.sweep.facing)  // headings relative to facing the scenario's point
    for (auto& p : poses)
      p.theta = geometry::wrap_angle(
          p.theta + std::atan2(base.sweep.face[1] - p.y, base.sweep.face[0] - p.x));
  std::vector<SweepStart> starts;
  for (std::size_t i = 0; i < poses.size(); ++i)
    starts.push_back(
        {static_cast<int>(i), poses[i], static_cast<int>(o.seed) + static_cast<int>(i)});
  return starts;
}

std::array<double, 2> wilson_interval(int successes, int n, double z) {
  if (n <= 0) return {0.0, 1.0};
  const double p = static_cast<double>(successes) / n, z2 = z * z;
  const double centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
  const double half = z / (1.0 + z2 / n) * std::sqrt(p * (1.0 - p) / n + z2 / (4.0 * n * n));
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

namespace {

/// SweepOptions::shared_dir, created, or a new temporary folder for it.
std::string shared_folder(const SweepOptions& o, const std::string& scenario) {
  namespace fs = std::filesystem;
  static std::atomic<int> counter{0};
  const fs::path dir =
      !o.shared_dir.empty()
          ? fs::path(o.shared_dir)
          : fs::temp_directory_path() /
                fmt::format("visnav-sweep-{}-{}-{}", fs::path(scenario).stem().string(),
                            static_cast<long>(::getpid()), counter++);
  std::error_code ec;
  fs::create_directories(dir, ec);
  require(!ec, "sweep: cannot create {} for what the starts share ({})", dir.string(),
          ec.message());
  return fs::absolute(dir).lexically_normal().string();
}

}  // namespace

SweepResult run_sweep(const std::string& scenario, const SweepOptions& o) {
  require(o.shards >= 1 && o.shard >= 1 && o.shard <= o.shards,
          "--shard {}/{}: expected I/K with 1 <= I <= K", o.shard, o.shards);
  const std::vector<SweepStart> all = sweep_starts(scenario, o);  // also checks the scenario
  std::vector<std::string> base = o.run_overrides();
  std::vector<SweepStart> mine;
  for (const auto& s : all)
    if (s.index % o.shards == o.shard - 1) mine.push_back(s);

  SweepResult result;
  // What identifies the sweep (not the sharding: K merged shards equal the unsharded sweep).
  const Scenario scenario_base = load_scenario(scenario, base);
  result.sweep = {
      {"scenario", scenario},
      {"system", scenario_base.system},
      {"start_domain", start_domain_record(scenario_base, o)},
      {"seed", o.seed},
      {"starts", all.size()},
      {"overrides", o.overrides},
      {"faults", o.faults.empty() ? json(nullptr) : json(o.faults)},
      {"grid", o.grid ? json(*o.grid) : json(nullptr)},
      {"domain", o.domain ? json::array({o.domain->x0, o.domain->x1, o.domain->y0, o.domain->y1,
                                         o.domain->th0_deg, o.domain->th1_deg})
                          : json(nullptr)}};
  // Not part of what identifies the sweep: each shard writes its own copy (the same content).
  const SystemInfo& system = find_system(scenario_base.system);
  if (system.share && !mine.empty()) {
    const std::vector<std::string> shared =
        system.share(scenario_base, shared_folder(o, scenario));
    base.insert(base.end(), shared.begin(), shared.end());
    if (!shared.empty()) result.sweep["shared"] = shared;
  }
  result.runs.resize(mine.size());  // (an interrupted sweep keeps only the runs it did)
  std::atomic<std::size_t> next{0};
  std::mutex progress_mutex;
  int done = 0;
  auto worker = [&] {
    // After an interruption the started runs end as "interrupted" and no new one starts.
    for (std::size_t i = next++; i < mine.size() && !interrupt_requested(); i = next++) {
      result.runs[i] = run_one(scenario, mine[i], base, o.run);
      std::lock_guard lock(progress_mutex);
      ++done;
      if (o.on_run) o.on_run(result.runs[i]);
      if (o.progress) o.progress(done, static_cast<int>(mine.size()));
    }
  };
  const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int jobs =
      std::clamp(o.jobs > 0 ? o.jobs : hw, 1, std::max(1, static_cast<int>(mine.size())));
  std::vector<std::thread> threads;
  for (int j = 1; j < jobs; ++j) threads.emplace_back(worker);
  worker();
  for (auto& t : threads) t.join();
  result.runs.erase(std::remove_if(result.runs.begin(), result.runs.end(),
                                   [](const json& r) { return r.is_null(); }),
                    result.runs.end());
  if (interrupt_requested()) result.sweep["interrupted"] = true;
  result.summary = summarize_sweep(result.sweep, result.runs);
  return result;
}

json summarize_sweep(const json& sweep, const std::vector<json>& runs) {
  int successes = 0;
  std::vector<double> pos, head, pos_ok, head_ok, frame_ms;
  std::map<std::string, int> reasons;
  int fov_runs = 0, fov_violating = 0;
  // Each success check over the runs: how often it failed and its measured values' quantiles.
  std::map<std::string, json> check_rules;
  std::map<std::string, int> check_failed;
  std::map<std::string, std::vector<double>> check_values;
  for (const auto& r : runs) {
    if (r.contains("checks") && r["checks"].is_array())
      for (const auto& c : r["checks"]) {
        const std::string name = c.value("name", std::string());
        check_rules.emplace(name, json{{"rule", c["rule"]}, {"limit", c["limit"]}});
        check_failed[name] += !c.value("passed", false);
        if (c["value"].is_number()) check_values[name].push_back(c["value"].get<double>());
      }
    const bool ok = r.value("success", false);
    if (r.contains("fov_violations")) {
      ++fov_runs;
      fov_violating += r["fov_violations"].get<int>() > 0;
    }
    successes += ok;
    pos.push_back(number(r, "position_error_m"));
    head.push_back(number(r, "heading_error_deg"));
    if (ok) {
      pos_ok.push_back(pos.back());
      head_ok.push_back(head.back());
    } else {
      ++reasons[r.value("reason", std::string("unknown"))];
    }
    frame_ms.push_back(number(r, "frame_ms_median"));
  }
  const int n = static_cast<int>(runs.size());
  const auto ci = wilson_interval(successes, n);
  json checks = json::object();
  for (auto& [name, rule] : check_rules) {
    rule["failed"] = check_failed[name];
    rule["values"] = quantiles(check_values[name]);
    checks[name] = rule;
  }
  json fov = nullptr;
  if (fov_runs > 0) fov = {{"runs", fov_runs}, {"runs_with_violations", fov_violating}};
  return {{"sweep", sweep},
          {"runs", n},
          {"successes", successes},
          {"success_rate", n > 0 ? static_cast<double>(successes) / n : 0.0},
          {"wilson95", {ci[0], ci[1]}},
          {"position_error_m", {{"all", quantiles(pos)}, {"successes", quantiles(pos_ok)}}},
          {"heading_error_deg", {{"all", quantiles(head)}, {"successes", quantiles(head_ok)}}},
          {"checks", checks},
          {"failure_reasons", reasons},
          {"fov", fov},
          {"timing", {{"frame_ms_median", quantiles(frame_ms)}}}};
}

void write_sweep(const std::string& dir, const SweepResult& result) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  require(!ec, "{}: cannot create the sweep folder ({})", dir, ec.message());
  {
    std::ofstream out(dir + "/runs.jsonl");
    for (const auto& r : result.runs) out << r.dump() << "\n";
    require(static_cast<bool>(out), "{}/runs.jsonl: cannot be written", dir);
  }
  // Every failed start as a scenario file that reproduces it (none left from an earlier sweep
  // into the same folder).
  fs::remove_all(dir + "/failures", ec);
  const std::string scenario = result.sweep.value("scenario", std::string());
  const std::string stem = fs::path(scenario).stem().string();
  for (const auto& r : result.runs) {
    if (r.value("success", false)) continue;
    fs::create_directories(dir + "/failures");
    ConfigNode root = load_scenario_node(scenario, r["overrides"].get<std::vector<std::string>>());
    const std::string name = fmt::format("{}-start-{}", stem, r["index"].get<int>());
    root.apply_override("name=" + name);
    std::ofstream f(dir + "/failures/" + name + ".yaml");
    f << "# Reproduces start " << r["index"].get<int>() << " of a sweep of " << scenario << " ("
      << r.value("reason", std::string()) << ")\n"
      << YAML::Dump(root.yaml()) << "\n";
  }
  io::SvgPlot::Options po;
  po.title = fmt::format("{}: {} of {} starts succeeded", stem,
                         result.summary.value("successes", 0), result.summary.value("runs", 0));
  po.x_label = "start x [m]";
  po.y_label = "start y [m]";
  po.equal_aspect = true;
  po.auto_height = true;
  io::SvgPlot plot(po);
  io::MarkerSeries ok{"success", {}, {}, io::MarkerShape::kCircle, "#2ca02c", 4.0, true};
  io::MarkerSeries bad{"failure", {}, {}, io::MarkerShape::kCross, "#d62728", 5.0, true};
  for (const auto& r : result.runs) {
    auto& s = r.value("success", false) ? ok : bad;
    s.xs.push_back(r["start"]["x"].get<double>());
    s.ys.push_back(r["start"]["y"].get<double>());
  }
  plot.add_markers(ok);
  plot.add_markers(bad);
  plot.save(dir + "/sweep.svg");
  io::write_json_file(dir + "/summary.json", result.summary);
}

SweepResult merge_sweeps(const std::vector<std::string>& dirs, bool* complete) {
  require(!dirs.empty(), "sweep merge: give the shard folders");
  SweepResult merged;
  std::map<int, json> by_index;
  for (const auto& d : dirs) {
    const std::string summary_path = d + "/summary.json";
    std::error_code ec;
    require(fs::is_regular_file(summary_path, ec), "{}: no summary.json (not a finished sweep)", d);
    json summary;
    try {
      summary = json::parse(std::ifstream(summary_path));
    } catch (const std::exception& e) {
      fail("{}: malformed JSON ({})", summary_path, e.what());
    }
    json sweep = summary.value("sweep", json::object());
    // Each shard shares its own copy of the same work (its own map.yml): not what tells sweeps
    // apart. The merged sweep keeps the first shard's.
    if (!merged.sweep.is_null() && merged.sweep.contains("shared"))
      sweep["shared"] = merged.sweep["shared"];
    if (merged.sweep.is_null()) {
      merged.sweep = sweep;
    } else {
      require(sweep == merged.sweep, "{}: a shard of another sweep ({} vs {})", d, sweep.dump(),
              merged.sweep.dump());
    }
    std::ifstream in(d + "/runs.jsonl");
    require(static_cast<bool>(in), "{}/runs.jsonl: cannot be read", d);
    int line_no = 0;
    for (std::string line; std::getline(in, line);) {
      ++line_no;
      if (line.empty()) continue;
      json r;
      try {
        r = json::parse(line);
      } catch (const std::exception&) {
        fail("{}/runs.jsonl line {}: malformed JSON", d, line_no);
      }
      require(r.contains("index") && r["index"].is_number_integer(),
              "{}/runs.jsonl line {}: no start index", d, line_no);
      const int k = r["index"].get<int>();
      require(!by_index.count(k), "{}: start {} is in two shards", d, k);
      by_index[k] = std::move(r);
    }
  }
  for (auto& [k, r] : by_index) merged.runs.push_back(std::move(r));
  if (complete) *complete = merged.runs.size() == merged.sweep.value("starts", std::size_t{0});
  merged.summary = summarize_sweep(merged.sweep, merged.runs);
  return merged;
}

}  // namespace visnav::runtime
