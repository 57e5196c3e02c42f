// horizon: roll and pitch from a forward camera's horizon.
#include "commands.hpp"

#include "horizon/types.hpp"
#include "horizon/version.hpp"

#include <opencv2/core/utils/logger.hpp>

#include <cstdio>
#include <map>

int main(int argc, char** argv) {
  // OpenCV's backends warn on stderr about what every live source lacks (a position, a duration);
  // the rows and our own messages say what matters.
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);
  CLI::App app{"horizon: roll and pitch from the horizon line of a forward-looking camera"};
  app.set_version_flag("--version", std::string("horizon ") + HORIZON_VERSION);
  app.require_subcommand(1);
  std::map<CLI::App*, horizon::cli::Runner> runners;
  auto add = [&](horizon::cli::Runner r) { runners[app.get_subcommands({}).back()] = std::move(r); };
  add(horizon::cli::add_detect(app));
  add(horizon::cli::add_eval(app));
  add(horizon::cli::add_simulate(app));
  add(horizon::cli::add_demo(app));
  add(horizon::cli::add_enhance(app));
  add(horizon::cli::add_compare(app));
  add(horizon::cli::add_heading(app));
  add(horizon::cli::add_sun(app));
  // Exit status: 0 done, 1 some frames or inputs could not be read (each reported), 2 a bad
  // command line, option value or camera file, 3 an unexpected error. --help and --version: 0.
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) { return app.exit(e) == 0 ? 0 : 2; }
  try {
    for (auto* sub : app.get_subcommands()) return runners.at(sub)();
  } catch (const horizon::Error& e) {
    std::fprintf(stderr, "horizon: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "horizon: unexpected error: %s\n", e.what());
    return 3;
  }
  return 0;
}
