// Issue 16 item 2: are the reported standard deviations honest? Simulated sessions with the
// structure of a real one (30 s of rest, 12 (or 6) hand-placed poses at one temperature, a hand
// that sways by ~0.06° while "at rest", white noise as the simulator's), with and without three
// known full turns (Ferraris), over 50 seeds. For every calibrated channel parameter (gains and
// offsets of both sensors) the error against the simulated truth is compared with the reported σ.
//
// Oracle (README "Standard deviations"): if σ is honest, err/σ is close to N(0, 1), so
//  - |err| ≤ 2σ for 95.4 % of the pairs. Over the 150 pairs of one kind (50 seeds × 3 channels)
//    the binomial standard deviation of that fraction is √(0.954·0.046/150) = 1.7 %; ≥ 88 %
//    overall (600 pairs per session kind, 0.85 % std) and ≥ 85 % per kind are ≥ 4 std below.
//  - the median of |err|/σ is the median of |N(0, 1)|, 0.674 (slightly less for the Student-t
//    σ of a small ν). The sample median of n = 150 has std 1/(2 f √n) = 0.064, f = 2φ(0.674) =
//    0.636 the density of |N(0,1)| there; [0.4, 1.0] is 4–5 std wide on each side. A σ 2× too
//    small gives a median of 1.35, 2× too large 0.34: both fail, as does "coverage 100 % with a
//    σ 10× too big".
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "calib_synthetic.hpp"

namespace {

constexpr int kSeeds = 50;

struct Tally {
  int inside = 0;
  std::vector<double> ratio;  // |err| / σ (inf when σ = 0)
  void add(double err, double sigma) {
    const double r = sigma > 0.0 ? std::fabs(err) / sigma : std::numeric_limits<double>::infinity();
    ratio.push_back(r);
    if (r <= 2.0) ++inside;
  }
  double coverage() const { return ratio.empty() ? 0.0 : inside / double(ratio.size()); }
  double median() const {
    std::vector<double> v = ratio;
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    return v[v.size() / 2];
  }
};

synthetic::Truth session(unsigned seed, bool turns, int poses) {
  synthetic::Truth t = synthetic::triad_truth();
  t.poses_per_temperature = poses;
  t.temperatures = {25.0};  // β cannot be identified and is fixed at 0: the truth's T − 25 = 0
  t.sway = 1e-3;            // rad per axis, ~0.06°: a hand-placed IMU is never quite still
  t.seed = seed;
  if (turns) t.turn_after = {0, 2, 4};  // z, y, x vertical (the first faces): a turn about each
  return t;
}

// Tallies of accel gain, accel offset, gyro gain, gyro offset.
void run(bool turns, int poses, Tally (&tally)[4], int& warned) {
  for (unsigned seed = 1; seed <= kSeeds; ++seed) {
    const synthetic::Truth truth = session(seed, turns, poses);
    std::vector<fusegraph::calib::TurnSegment> segments;
    const fusegraph::calib::ImuLog log = synthetic::generate(truth, &segments);
    fusegraph::calib::CalibrationOptions o = synthetic::options_for(truth);
    o.gyro_turns = segments;
    const fusegraph::calib::CalibrationReport r = fusegraph::calib::calibrate_imu(log, o);
    for (const std::string& w : r.warnings) {
      if (w.find(".gain (body") != std::string::npos) ++warned;
    }
    const fusegraph::ImuSensorCalibration* sensors[2] = {&r.calibration.accelerometer,
                                                         &r.calibration.gyroscope};
    const std::vector<synthetic::Channel>* truths[2] = {&truth.accel, &truth.gyro};
    for (std::size_t s = 0; s < 2; ++s) {
      for (std::size_t j = 0; j < truths[s]->size(); ++j) {
        const auto& c = sensors[s]->channels[j];
        const auto& t = (*truths[s])[j];
        tally[2 * s].add(c.gain - t.gain, c.gain_std);
        tally[2 * s + 1].add(c.offset - t.offset, c.offset_std);
      }
    }
  }
}

void check(const char* what, bool turns, int poses) {
  Tally tally[4];
  int warned = 0;  // gains named as weakly determined (for the record: the σ decide)
  run(turns, poses, tally, warned);
  std::printf("%s: %d weak-gain warnings over %d sessions\n", what, warned, kSeeds);
  const char* kinds[4] = {"accel gain", "accel offset", "gyro gain", "gyro offset"};
  int inside = 0, total = 0;
  for (int k = 0; k < 4; ++k) {
    std::printf("%s, %s: |err| <= 2 sigma for %.1f %% of %zu, median |err|/sigma %.2f\n", what,
                kinds[k], 100.0 * tally[k].coverage(), tally[k].ratio.size(), tally[k].median());
    EXPECT_GE(tally[k].coverage(), 0.85) << what << ", " << kinds[k];
    EXPECT_GE(tally[k].median(), 0.4) << what << ", " << kinds[k];
    EXPECT_LE(tally[k].median(), 1.0) << what << ", " << kinds[k];
    inside += tally[k].inside;
    total += static_cast<int>(tally[k].ratio.size());
  }
  std::printf("%s: overall %.1f %% of %d\n", what, 100.0 * inside / total, total);
  EXPECT_GE(inside, 0.88 * total) << what;
}

}  // namespace

TEST(CalibCoverage, PosesOnlyTwoSigmaHoldsNinetyFivePercent) { check("poses only", false, 12); }

TEST(CalibCoverage, PosesAndTurnsTwoSigmaHoldsNinetyFivePercent) {
  check("poses and turns", true, 12);
}

// The six-pose session without turns: 7 intervals leave the accelerometer ν = 1, too
// few to estimate the residuals' scale; its σ are the measured noise's propagation.
TEST(CalibCoverage, SixFacesTwoSigmaHoldsNinetyFivePercent) { check("six faces", false, 6); }
