// `visnav render-chessboards SCENARIO --out DIR [--views N] [--board COLSxROWS] [--square M]
// [--seed S] [--set key=value ...]`: chessboard images rendered with the scenario's true camera
// (its intrinsics, lens distortion, supersampling and noise), to calibrate it with
// `visnav calibrate DIR/*.png --board COLSxROWS --square M` (scripts/make-colour-calibration).
#include <filesystem>
#include <iostream>
#include <opencv2/imgcodecs.hpp>

#include "command.hpp"
#include "systems/ibvs_colour/lens_correction.hpp"
#include "visnav/camera/calibration.hpp"
#include "visnav/core/error.hpp"

namespace visnav::cli {
namespace {

struct RenderBoardArgs {
  std::string scenario, out, board = "6x4";
  std::vector<std::string> overrides;
  double square = 0.07;
  int views = 20;
  std::uint64_t seed = 1;
};

int run(const RenderBoardArgs& a) {
  const runtime::Scenario s = runtime::load_scenario(a.scenario, a.overrides);
  const camera::BoardSpec board = camera::parse_board(a.board, a.square);
  board.validate();
  systems::ChessboardViewOptions o;
  o.cols = board.cols;
  o.rows = board.rows;
  o.square_m = board.square_m;
  o.views = a.views;
  o.seed = a.seed;
  const std::vector<cv::Mat> images = systems::render_chessboard_views(s, o);
  std::filesystem::create_directories(a.out);
  for (std::size_t i = 0; i < images.size(); ++i) {
    const std::string path = fmt::format("{}/board{:02d}.png", a.out, i + 1);
    require(cv::imwrite(path, images[i]), "{}: cannot be written", path);
  }
  std::cout << fmt::format("wrote {} views of a {}x{} board ({} m squares) seen by '{}' to {}\n",
                           images.size(), board.cols, board.rows, board.square_m, s.name, a.out);
  return 0;
}

const bool registered = register_command(33, [](CLI::App& app) -> Runner {
  auto a = std::make_shared<RenderBoardArgs>();
  auto* sub = app.add_subcommand("render-chessboards",
                                 "Render chessboard views with a scenario's camera (to calibrate)");
  sub->add_option("scenario", a->scenario, "Scenario file or built-in name")->required();
  sub->add_option("--out", a->out, "Folder for board01.png ...")->required();
  sub->add_option("--views", a->views, "Number of views (3..1000)");
  sub->add_option("--board", a->board, "Inner corners COLSxROWS");
  sub->add_option("--square", a->square, "Square size in metres");
  sub->add_option("--seed", a->seed, "Pixel noise seed");
  sub->add_option("--set", a->overrides, "Scenario override key=value (repeatable)");
  return [a] { return run(*a); };
});

}  // namespace
}  // namespace visnav::cli
