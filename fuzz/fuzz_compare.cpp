// `horizon compare`'s readers: a prediction table and a reference table (the input split at its
// first NUL byte) give matched series with finite tracker output, or horizon::Error.
#include "fuzz_util.hpp"

#include "compare.hpp"

#include "horizon/error.hpp"

#include <algorithm>
#include <cmath>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace horizon;
  const uint8_t* cut = std::find(data, data + size, uint8_t(0));
  cli::CompareArgs a;
  a.pred = fuzz::write_input("pred.csv", data, size_t(cut - data));
  a.ref = cut == data + size ? a.pred : fuzz::write_input("ref.csv", cut + 1, size_t(data + size - cut - 1));
  a.fps = 30;
  TrackerParams kalman, gaussian;
  kalman.filter = Filter::kKalman;
  gaussian.filter = Filter::kGaussian;
  try {
    const cli::Series s = cli::read_series(a, kalman, gaussian);
    FUZZ_CHECK(!s.t.empty());
    for (int k = 1; k <= 2; ++k)
      for (size_t i = 0; i < s.t.size(); ++i) {
        const double roll = s.roll[k][i], pitch = s.pitch[k][i];
        FUZZ_CHECK(std::isnan(roll) || (roll > -180 && roll <= 180));
        FUZZ_CHECK(std::isnan(pitch) || std::fabs(pitch) <= 90);
      }
    const std::array<double, 2> sigma = cli::print_error_table(s);
    FUZZ_CHECK(!(sigma[0] < 0) && !(sigma[1] < 0));
  } catch (const Error&) {}
  return 0;
}
