// Uses the installed visnav: a built-in scenario (visnav::runtime, with the embedded scenarios) and
// the two-view pipeline on a real image pair (visnav::vision, OpenCV).
#include <iostream>
#include <visnav/core/error.hpp>
#include <visnav/runtime/scenario.hpp>
#include <visnav/vision/two_view_report.hpp>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: visnav_consumer IMG1 IMG2\n";
    return 2;
  }
  try {
    const visnav::runtime::Scenario s =
        visnav::runtime::load_scenario("epipolar-homing-points", {});
    std::cout << "scenario " << s.name << " system " << s.system << "\n";
    const auto pair = visnav::vision::analyse_image_pair(
        visnav::vision::read_colour_image(argv[1]), visnav::vision::read_colour_image(argv[2]));
    const auto& g = pair.geometry;
    std::cout << "two-view model " << (pair.homography_model() ? "H" : "F") << " inliers "
              << (pair.homography_model() ? g.homography : g.fundamental).num_inliers << " of "
              << pair.matches.size() << "\n";
  } catch (const visnav::Error& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }
  return 0;
}
