// visnav reproduce: each paper's experiments, the paper's method beside ours, one page a paper.
#include <fmt/format.h>

#include <iostream>

#include "command.hpp"
#include "visnav/core/error.hpp"
#include "visnav/runtime/reproduce.hpp"

namespace visnav::cli {
namespace {

struct ReproduceArgs {
  std::string paper = "all";
  std::string out = "reproduce";
  bool quick = false;
  int jobs = 0;
};

int reproduce_command(const ReproduceArgs& a) {
  std::vector<const runtime::Paper*> chosen;
  if (a.paper == "all") {
    for (const auto& p : runtime::papers()) chosen.push_back(&p);
  } else {
    chosen.push_back(&runtime::find_paper(a.paper));
  }
  stop_runs_on_signals();
  bool every_row = true;
  for (const runtime::Paper* p : chosen) {
    std::cerr << fmt::format("{}: {}\n", p->id, p->title);
    runtime::ReproduceOptions o;
    o.out_dir = a.out;
    o.quick = a.quick;
    o.jobs = a.jobs;
    o.progress = [](int done, int all, const std::string& what) {
      std::cerr << fmt::format("  [{}/{}] {}\n", done, all, what);
    };
    const runtime::ReproduceResult r = runtime::reproduce(*p, o);
    for (const auto& row : r.rows) every_row = every_row && row.value("status", "") != "error";
    std::cout << fmt::format("  wrote {} ({} rows)\n", r.page, r.rows.size());
  }
  return every_row ? 0 : 1;
}

const bool registered = register_command(14, [](CLI::App& app) -> Runner {
  auto a = std::make_shared<ReproduceArgs>();
  auto* sub = app.add_subcommand(
      "reproduce", "Run a paper's experiments as the paper ran them and ours: one HTML page each");
  std::string ids;
  for (const auto& p : runtime::papers()) ids += (ids.empty() ? "" : ", ") + p.id;
  sub->add_option("paper", a->paper, "Paper (" + ids + ") or all (default)");
  sub->add_option("--out", a->out, "Folder for <paper>.html and <paper>.json (default reproduce)");
  sub->add_flag("--quick", a->quick, "Only a few variants of each figure (CI)");
  sub->add_option("--jobs", a->jobs, "Runs in parallel (default: all hardware threads)");
  return [a] { return reproduce_command(*a); };
});

}  // namespace
}  // namespace visnav::cli
