// The subcommands of `horizon`, one file each.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>

namespace horizon::cli {

using Runner = std::function<int()>;

// Each adds its subcommand to `app` and returns the function that runs it once parsed.
Runner add_detect(CLI::App& app);
Runner add_eval(CLI::App& app);
Runner add_simulate(CLI::App& app);
Runner add_demo(CLI::App& app);
Runner add_enhance(CLI::App& app);
Runner add_compare(CLI::App& app);
Runner add_heading(CLI::App& app);
Runner add_sun(CLI::App& app);

}  // namespace horizon::cli
