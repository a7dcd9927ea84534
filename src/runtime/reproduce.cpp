#include "visnav/runtime/reproduce.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <opencv2/imgcodecs.hpp>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "visnav/core/error.hpp"
#include "visnav/geometry/pose2.hpp"
#include "visnav/io/base64.hpp"
#include "visnav/io/json_io.hpp"
#include "visnav/io/svg_plot.hpp"
#include "visnav/runtime/run_scenario.hpp"
#include "visnav/runtime/runner.hpp"
#include "visnav/runtime/simulation.hpp"

namespace visnav::runtime {

namespace {

using json = nlohmann::json;
using Series = std::map<std::string, std::vector<double>>;

struct Job {
  const PaperExperiment* experiment;
  const PaperVariant* variant;
  const PaperConfig* config;
};

/// The camera's frames of one run, evenly thinned to at most kKept while the run goes on (the
/// run's length is not known in advance), plus its last frame: the "frames" figures' source.
class FrameStrip {
 public:
  void add(double t, const cv::Mat& image) {
    last_ = {t, image.clone()};
    if (seen_++ % stride_) return;
    kept_.push_back(last_);
    if (kept_.size() < kKept) return;
    for (std::size_t i = 0; 2 * i < kept_.size(); ++i) kept_[i] = kept_[2 * i];
    kept_.resize((kept_.size() + 1) / 2);
    stride_ *= 2;
  }
  /// `n` frames evenly spaced from the first to the last (fewer if the run had fewer).
  std::vector<std::pair<double, cv::Mat>> pick(std::size_t n) const {
    std::vector<std::pair<double, cv::Mat>> all = kept_, out;
    if (!last_.second.empty() && (all.empty() || all.back().first < last_.first))
      all.push_back(last_);
    if (all.empty() || n == 0) return out;
    n = std::min(n, all.size());
    for (std::size_t k = 0; k < n; ++k)
      out.push_back(all[n == 1 ? all.size() - 1 : k * (all.size() - 1) / (n - 1)]);
    return out;
  }

 private:
  static constexpr std::size_t kKept = 64;
  std::vector<std::pair<double, cv::Mat>> kept_;
  std::pair<double, cv::Mat> last_;
  std::size_t seen_ = 0, stride_ = 1;
};

struct Done {
  json row;
  Series series;
  json arrays;  ///< metrics.json arrays the "curve" and "scatter" figures ask for, by pointer
  FrameStrip frames;  ///< the camera's frames, when a "frames" figure asks for them
  std::map<std::string, std::string> plots;  ///< the "plot" figures' SVGs, by name
};

bool from_metrics(const PaperFigure& f) { return f.kind == "curve" || f.kind == "scatter"; }

void append(Series& s, const std::string& name, double value, std::size_t step) {
  auto& v = s[name];
  v.resize(step, std::nan(""));  // a column missing in some steps keeps its place
  v.push_back(value);
}

Done run_job(const Paper& paper, const Job& job) {
  const PaperExperiment& e = *job.experiment;
  const std::vector<std::string> overrides = run_overrides(e, *job.variant, *job.config);
  std::set<std::string> wanted, plots;
  bool want_frames = false;
  for (const auto& f : e.figures) {
    want_frames = want_frames || f.kind == "frames";
    if (f.kind == "plot")
      plots.insert(f.columns.begin(), f.columns.end());
    else if (!from_metrics(f) && f.kind != "frames")
      wanted.insert(f.columns.begin(), f.columns.end());
  }
  Done d;
  d.row = {{"experiment", e.id}, {"variant", job.variant->label}, {"config", job.config->name},
           {"paper", e.paper}};
  try {
    const Scenario s = load_scenario(e.scenario, overrides);
    RunScenarioOptions o;
    o.write_outputs = false;
    std::size_t step = 0;
    o.on_step = [&](const Pipeline&, const StepRecord& r) {
      append(d.series, "t", r.t, step);
      if (r.true_pose) {
        append(d.series, "true_x", r.true_pose->x, step);
        append(d.series, "true_y", r.true_pose->y, step);
        append(d.series, "true_theta_deg", geometry::rad2deg(r.true_pose->theta), step);
      }
      auto take = [&](const std::vector<std::pair<std::string, double>>& diagnostics) {
        for (const auto& [name, value] : diagnostics)
          if (wanted.count(name)) append(d.series, name, value, step);
      };
      if (r.observation) take(r.observation->diagnostics);
      if (r.observation && wanted.count("points"))
        for (std::size_t i = 0; i < r.observation->points.size(); ++i) {
          append(d.series, fmt::format("point{}_u", i), r.observation->points[i].x(), step);
          append(d.series, fmt::format("point{}_v", i), r.observation->points[i].y(), step);
        }
      if (r.control) take(r.control->diagnostics);
      if (want_frames && r.frame && !r.frame->image.empty()) d.frames.add(r.t, r.frame->image);
      ++step;
    };
    Simulation sim(s, o);
    while (sim.observe()) sim.act();
    const RunScenarioResult result = sim.finish();
    if (!plots.empty())
      for (auto& [name, svg] : sim.pipeline().extra_plots(sim.log()))
        if (plots.count(name)) d.plots[name] = std::move(svg);
    const json& m = result.metrics;
    d.row["success"] = result.success;
    d.row["status"] = m.value("status", std::string());
    d.row["reason"] = m.value("reason", std::string());
    d.row["sim_time_s"] = m.value("sim_time_s", 0.0);
    d.row["position_error_m"] = m["final"].value("position_error_m", std::nan(""));
    d.row["heading_error_deg"] = m["final"].value("heading_error_deg", std::nan(""));
    for (const auto& c : paper.columns) {
      const json::json_pointer p(c.pointer);
      d.row[c.label] = m.contains(p) ? m[p] : json(nullptr);
    }
    for (const auto& f : e.figures)
      if (from_metrics(f) && !f.columns.empty()) {
        const json::json_pointer p(f.columns[0]);
        if (m.contains(p)) d.arrays[f.columns[0]] = m[p];
      }
  } catch (const Error& err) {
    d.row["success"] = false;
    d.row["status"] = "error";
    d.row["reason"] = err.what();
  }
  return d;
}

std::string number(const json& v, const char* format = "{:.3f}") {
  if (!v.is_number()) return v.is_string() ? v.get<std::string>() : "-";
  const double x = v.get<double>();
  return std::isfinite(x) ? fmt::format(fmt::runtime(format), x) : "-";
}

std::string figure_svg(const PaperFigure& f, const PaperConfig& config,
                       const std::vector<const Done*>& runs) {
  io::SvgPlot::Options o;
  o.title = fmt::format("{} ({})", f.title, config.name);
  o.width = 560;
  o.height = 340;
  if (f.kind == "path") {
    o.x_label = "x (m)";
    o.y_label = "y (m)";
    o.equal_aspect = true;
    o.auto_height = true;
  } else if (f.kind == "image") {
    o.x_label = "u (px)";
    o.y_label = "v (px)";
    o.invert_y = true;
  } else if (from_metrics(f)) {
    o.x_label = f.columns.size() > 1 ? f.columns[1] : "";
    o.y_label = f.y_label;
    o.equal_aspect = f.kind == "scatter";
    o.auto_height = f.kind == "scatter";
  } else {
    o.x_label = "time (s)";
    o.y_label = f.y_label;
    o.robust_y = io::RobustRange{};
  }
  io::SvgPlot plot(o);
  for (const std::string& name : {std::string(), config.name})
    if (const auto it = f.background.find(name); it != f.background.end())
      for (const PaperCurve& c : it->second)
        plot.add_line({c.name, c.xs, c.ys, "#888888", c.dashed, 1.0});
  const auto& palette = io::plot_palette();
  if (from_metrics(f)) {
    // The first run's array: its objects' fields as x and y.
    const json* a = nullptr;
    if (!runs.empty() && f.columns.size() > 2 && runs[0]->arrays.contains(f.columns[0]))
      a = &runs[0]->arrays[f.columns[0]];
    if (!a || !a->is_array()) return plot.to_svg();
    auto field = [&](const std::string& name, bool log) {
      std::vector<double> v;
      for (const auto& item : *a) {
        const double x = item.contains(name) && item[name].is_number() ? item[name].get<double>()
                                                                      : std::nan("");
        v.push_back(log ? (x > 0 ? std::log10(x) : std::nan("")) : x);
      }
      return v;
    };
    if (f.kind == "curve") {
      for (std::size_t c = 2; c < f.columns.size(); ++c)
        plot.add_line(f.columns[c], field(f.columns[1], false), field(f.columns[c], true),
                      palette[(c - 2) % palette.size()]);
    } else {
      double lo = 0, hi = 0;
      for (std::size_t c = 1; c + 1 < f.columns.size(); c += 2) {
        io::MarkerSeries m{f.columns[c + 1] + " vs " + f.columns[c], field(f.columns[c], false),
                           field(f.columns[c + 1], false), io::MarkerShape::kCircle,
                           palette[(c / 2) % palette.size()], 2.0, true};
        for (double x : m.xs)
          if (std::isfinite(x)) lo = std::min(lo, x), hi = std::max(hi, x);
        plot.add_markers(m);
      }
      plot.add_line({"equal", {lo, hi}, {lo, hi}, "#555555", true, 1.0, true});
    }
    return plot.to_svg();
  }
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const Series& s = runs[i]->series;
    const std::string label = runs[i]->row["variant"].get<std::string>();
    const std::string colour = palette[i % palette.size()];
    auto column = [&](const std::string& name) {
      auto it = s.find(name);
      std::vector<double> v = it == s.end() ? std::vector<double>{} : it->second;
      v.resize(s.count("t") ? s.at("t").size() : 0, std::nan(""));
      return v;
    };
    if (f.kind == "path") {
      plot.add_line(label, column("true_x"), column("true_y"), colour);
    } else if (f.kind == "image" && f.columns.size() == 1 && f.columns[0] == "points") {
      for (int k = 0; s.count(fmt::format("point{}_u", k)); ++k)
        plot.add_line(k == 0 ? label : "", column(fmt::format("point{}_u", k)),
                      column(fmt::format("point{}_v", k)), colour);
    } else if (f.kind == "image") {
      for (std::size_t c = 0; c + 1 < f.columns.size(); c += 2)
        plot.add_line(f.columns.size() > 2 ? label + ": " + f.columns[c] : label,
                      column(f.columns[c]), column(f.columns[c + 1]), colour, c > 0);
    } else {
      for (std::size_t c = 0; c < f.columns.size(); ++c)
        plot.add_line(f.columns.size() > 1 ? label + ": " + f.columns[c] : label, column("t"),
                      column(f.columns[c]), colour, c > 0);
    }
  }
  if (f.kind == "path") plot.add_marker("goal", 0.0, 0.0, io::MarkerShape::kStar, "#000000");
  return plot.to_svg();
}

/// A "frames" figure: `columns[0]` frames of the configuration's first run, evenly spaced in
/// time, as inline JPEG images with their times.
std::string frames_html(const PaperFigure& f, const PaperConfig& config, const Done& run) {
  const std::size_t n = f.columns.empty() ? 4 : std::stoul(f.columns[0]);
  std::string h = fmt::format("<div class=\"figure frames\"><p><b>{} ({}, {})</b></p>",
                              io::xml_escape(f.title), io::xml_escape(config.name),
                              io::xml_escape(run.row["variant"].get<std::string>()));
  for (const auto& [t, image] : run.frames.pick(n)) {
    std::vector<unsigned char> jpeg;
    cv::imencode(".jpg", image, jpeg, {cv::IMWRITE_JPEG_QUALITY, 85});
    h += fmt::format(
        "<figure style=\"display:inline-block;margin:2px\"><img src=\"data:image/jpeg;base64,{}\" "
        "alt=\"frame at {:.1f} s\"><figcaption>t = {:.1f} s</figcaption></figure>",
        io::base64_encode({reinterpret_cast<const char*>(jpeg.data()), jpeg.size()}), t, t);
  }
  return h + "</div>\n";
}

std::string page_html(const Paper& paper, const std::vector<Done>& done, bool quick) {
  std::string h;
  h += "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>" +
       io::xml_escape(paper.title) + " - visnav reproduce</title>\n<style>";
  h += "body{font-family:sans-serif;max-width:1200px;margin:2em auto;color:#222}"
       "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:3px 8px;"
       "font-size:14px}th{background:#f0f0f0}.ok{color:#080}.bad{color:#b00}"
       ".figs{display:flex;flex-wrap:wrap;gap:8px}";
  h += "</style></head><body>\n";
  h += "<h1>" + io::xml_escape(paper.title) + "</h1>\n";
  h += fmt::format("<p>Written by <code>visnav reproduce {}{}</code>. Derivations and our own "
                   "measurements: <code>{}</code>. Success is judged on the simulator's truth.</p>\n",
                   paper.id, quick ? " --quick" : "", io::xml_escape(paper.doc));
  h += "<h2>Configurations</h2><ul>";
  for (const auto& c : paper.configs) {
    std::string sets;
    for (const auto& s : c.overrides) sets += " --set " + s;
    h += "<li><b>" + io::xml_escape(c.name) + "</b>: " + io::xml_escape(c.what) +
         (sets.empty() ? "" : " (<code>" + io::xml_escape(sets) + "</code>)") + "</li>";
  }
  h += "</ul><p>" + io::xml_escape(paper.demo) + "</p>\n";
  for (const auto& e : paper.experiments) {
    h += "<h2 id=\"" + e.id + "\">" + io::xml_escape(e.title) + "</h2>\n";
    h += "<p>Scenario <code>" + io::xml_escape(e.scenario) + "</code>. The paper: " +
         io::xml_escape(e.paper) + "</p>\n";
    for (const auto& [name, sets] : e.config_overrides) {
      std::string all;
      for (const auto& set : sets) all += " --set " + set;
      h += "<p>Here <b>" + io::xml_escape(name) + "</b> runs with <code>" +
           io::xml_escape(all.empty() ? std::string(" (none)") : all) + "</code>.</p>\n";
    }
    h += "<table><tr><th>variant</th><th>config</th>"
         "<th>success</th><th>status</th><th>position error (m)</th><th>heading error (deg)</th>";
    for (const auto& c : paper.columns) h += "<th>" + io::xml_escape(c.label) + "</th>";
    h += "<th>time (s)</th><th>the paper</th></tr>\n";
    for (const auto& d : done) {
      const json& r = d.row;
      if (r["experiment"] != e.id) continue;
      const bool ok = r.value("success", false);
      h += fmt::format(
          "<tr class=\"row\" data-experiment=\"{}\"><td>{}</td><td>{}</td><td class=\"{}\">{}"
          "</td><td title=\"{}\">{}</td><td>{}</td><td>{}</td>",
          e.id, io::xml_escape(r["variant"].get<std::string>()),
          io::xml_escape(r["config"].get<std::string>()), ok ? "ok" : "bad", ok ? "yes" : "no",
          io::xml_escape(r.value("reason", std::string())),
          io::xml_escape(r.value("status", std::string())), number(r.value("position_error_m", json())),
          number(r.value("heading_error_deg", json()), "{:.2f}"));
      for (const auto& c : paper.columns) h += "<td>" + number(r.value(c.label, json())) + "</td>";
      h += "<td>" + number(r.value("sim_time_s", json()), "{:.1f}") + "</td><td>" +
           io::xml_escape(e.paper) + "</td></tr>\n";
    }
    h += "</table>\n<div class=\"figs\">\n";
    for (const auto& f : e.figures)
      for (const auto& c : paper.configs) {
        std::vector<const Done*> runs;
        for (const auto& d : done)
          if (d.row["experiment"] == e.id && d.row["config"] == c.name) runs.push_back(&d);
        if (runs.empty()) continue;
        if (f.kind == "plot") {  // the system's own plot of each run, captioned
          for (const Done* d : runs)
            if (auto it = d->plots.find(f.columns.at(0)); it != d->plots.end())
              h += fmt::format("<div class=\"figure\"><p>{} ({}, {})</p>{}</div>\n",
                               io::xml_escape(f.title), io::xml_escape(c.name),
                               io::xml_escape(d->row["variant"].get<std::string>()), it->second);
        } else if (f.kind == "frames") {
          h += frames_html(f, c, *runs[0]);
        } else {
          h += "<div class=\"figure\">" + figure_svg(f, c, runs) + "</div>\n";
        }
      }
    h += "</div>\n";
  }
  h += "<h2>Deviations from the paper</h2><ul>";
  for (const auto& d : paper.deviations) h += "<li>" + io::xml_escape(d) + "</li>";
  h += "</ul></body></html>\n";
  return h;
}

}  // namespace

std::vector<std::string> run_overrides(const PaperExperiment& e, const PaperVariant& variant,
                                       const PaperConfig& config) {
  const auto own = e.config_overrides.find(config.name);
  std::vector<std::string> out = own != e.config_overrides.end() ? own->second : config.overrides;
  out.insert(out.end(), variant.overrides.begin(), variant.overrides.end());
  return out;
}

const Paper& find_paper(const std::string& id) {
  std::string known;
  for (const auto& p : papers()) {
    if (p.id == id) return p;
    known += (known.empty() ? "" : ", ") + p.id;
  }
  fail("reproduce: no paper '{}' (known: {}, all)", id, known);
}

ReproduceResult reproduce(const Paper& paper, const ReproduceOptions& options) {
  require(options.jobs >= 0, "reproduce: --jobs must be >= 0, got {}", options.jobs);
  std::vector<Job> jobs;
  for (const auto& e : paper.experiments)
    for (const auto& v : e.variants)
      if (!options.quick || v.quick)
        for (const auto& c : paper.configs) jobs.push_back({&e, &v, &c});
  std::filesystem::create_directories(options.out_dir);
  std::vector<Done> done(jobs.size());
  std::atomic<std::size_t> next{0};
  std::mutex progress_mutex;
  int finished = 0;
  auto worker = [&] {
    for (std::size_t i = next++; i < jobs.size() && !interrupt_requested(); i = next++) {
      done[i] = run_job(paper, jobs[i]);
      std::lock_guard lock(progress_mutex);
      ++finished;
      if (options.progress) {
        const json& r = done[i].row;
        options.progress(finished, static_cast<int>(jobs.size()),
                         fmt::format("{} / {} / {}: {} ({})", r["experiment"].get<std::string>(),
                                     r["variant"].get<std::string>(),
                                     r["config"].get<std::string>(),
                                     r.value("success", false) ? "success" : "failure",
                                     r.value("reason", std::string())));
      }
    }
  };
  const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int n = std::clamp(options.jobs > 0 ? options.jobs : hw, 1,
                           std::max(1, static_cast<int>(jobs.size())));
  std::vector<std::thread> threads;
  for (int j = 1; j < n; ++j) threads.emplace_back(worker);
  worker();
  for (auto& t : threads) t.join();
  require(!interrupt_requested(), "reproduce: interrupted; {} not written", paper.id);

  ReproduceResult result;
  result.rows = json::array();
  for (const auto& d : done) result.rows.push_back(d.row);
  const std::string base = (std::filesystem::path(options.out_dir) / paper.id).string();
  io::write_json_file(base + ".json", result.rows);
  result.page = base + ".html";
  io::write_text_file_atomic(result.page, page_html(paper, done, options.quick));
  return result;
}

}  // namespace visnav::runtime
