// horizon simulate OUT : rendered frames with exact truth, in the dataset layout `eval` reads.
#include "commands.hpp"

#include "horizon/sim.hpp"

#include <cstdio>

namespace horizon::cli {

namespace {
struct SimArgs {
  std::string out;
  SimOptions o;
  int width = 480, height = 300;
  uint64_t seed = 1;
};

int run_simulate(SimArgs a) {
  a.o.size = {a.width, a.height};
  a.o.seed = a.seed;
  a.o.scene.seed = a.seed;
  const auto rows = simulate_dataset(a.out, a.o);
  int with = 0;
  for (auto& r : rows) with += r.has_horizon;
  std::printf("horizon simulate: %zu frames (%d with a horizon) in %s: images/, masks/sky/, label.csv, truth.csv, camera.yaml\n",
              rows.size(), with, a.out.c_str());
  return 0;
}
}  // namespace

Runner add_simulate(CLI::App& app) {
  auto a = std::make_shared<SimArgs>();
  CLI::App* c = app.add_subcommand("simulate", "Render a synthetic forward camera with exact truth");
  c->add_option("out", a->out, "Output folder")->required();
  c->add_option("--frames,-n", a->o.frames, "Number of frames")->capture_default_str();
  c->add_option("--seed", a->seed, "Random seed (attitudes, textures, noise)")->capture_default_str();
  c->add_option("--width", a->width, "Image width")->capture_default_str();
  c->add_option("--height", a->height, "Image height")->capture_default_str();
  c->add_option("--hfov", a->o.hfov_deg, "Horizontal field of view, degrees")->capture_default_str();
  c->add_option("--max-roll", a->o.max_roll_deg, "Roll uniform in ±this, degrees")->capture_default_str();
  c->add_option("--max-pitch", a->o.max_pitch_deg, "Pitch uniform in ±this, degrees")->capture_default_str();
  c->add_option("--altitude", a->o.scene.altitude_m, "Altitude above the ground plane, m")->capture_default_str();
  c->add_option("--visibility", a->o.scene.visibility_m, "Visibility (haze), m; 0 = none")->capture_default_str();
  c->add_option("--clouds", a->o.scene.cloud_cover, "Cloud cover in [0, 1]")->capture_default_str();
  c->add_option("--noise", a->o.scene.noise_sigma, "Sensor noise sigma, grey levels")->capture_default_str();
  c->add_option("--brightness", a->o.scene.brightness, "Exposure factor (< 1 = low light)")->capture_default_str();
  c->add_flag("--overcast", a->o.scene.overcast, "Grey sky without blue");
  return [a] { return run_simulate(*a); };
}

}  // namespace horizon::cli
