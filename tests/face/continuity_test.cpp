// The deformation is continuous in the FAP values, with a Lipschitz-style bound: a small
// change of one FAP moves no vertex much further than the face's own linear scale says.
// A jump here is a flicker on screen and makes every codec's worst vertex error meaningless
// (spec/face.md, "Continuity"). Samples: seeded random frames (all 66 low-level FAPs within
// their ranges) and sweeps through the thresholds of the non-linear rules (lips meeting,
// the tongue at the lips, the lids meeting, the pupil going behind a lid).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "common/test_data.h"
#include "core/fap_table.h"
#include "player/face/face.h"
#include "player/face/visual_model.h"

namespace fapx {
namespace {

// The bound: |P(x + delta e_k) - P(x)| <= kFactor x L_k x |delta| + kSlack at every vertex,
// L_k the largest |d_k(v)| of the face's visual model (mm per FAPU at neutral, over all
// vertices). Away from neutral the slope of a FAP is not L_k: its region grows with its
// value (up to the stretch pi/2 x BlendedUnits::kSlope, about 1), the Shepard blend moves
// a point between two feature points by the difference of their values, and a lip pressed
// on the other lip carries half of it, an eye turned under a lid sinks behind it. Over
// these samples the largest ratio is 4.4 on the default face (lip corners far out) and
// 4.0 on CANDIDE-3 (the test prints it); 5 leaves room for that and still catches a
// jump: the tongue's former switches moved vertices by up to 500 x L_k x delta.
// kSlack (0.05 mm) absorbs float rounding of a whole-mesh deform.
constexpr double kFactor = 5.0;
constexpr double kSlack = 0.05;

struct Bound {
  std::array<double, kFapCount> per_fapu{};  // L_k, mm per FAPU (per AU for angles)
  double mm_per_unit = 0;
};

Bound bound_of(const Face& face) {
  Bound b;
  const VisualModel model = build_visual_model(face, "face");
  for (int fap = kFirstLowLevelFap; fap <= kFapCount; ++fap)
    b.per_fapu[static_cast<size_t>(fap - 1)] = model.largest_displacement(fap);
  b.mm_per_unit = millimetres_per_unit(face);
  return b;
}

FapFrame all_present() {
  FapFrame frame;
  for (int fap = kFirstLowLevelFap; fap <= kFapCount; ++fap) frame.set(fap, 0.0);
  return frame;
}

double largest_move(const Mesh& a, const Mesh& b, double mm_per_unit, size_t* where) {
  double worst = 0;
  for (size_t v = 0; v < a.positions.size(); ++v) {
    const double d = (a.positions[v] - b.positions[v]).norm();
    if (d > worst) {
      worst = d;
      *where = v;
    }
  }
  return worst * mm_per_unit;
}

struct Checker {
  Checker(const Face& f, const Bound& b) : face(f), bound(b) {}
  const Face& face;
  Bound bound;
  double worst_ratio = 0;
  int failures = 0;
  std::string first_failures;

  // Deforms at base and at base with fap moved by delta, and checks the bound.
  void check(const FapFrame& base, const Mesh& at_base, int fap, double delta,
             const std::string& what) {
    FapFrame moved = base;
    moved.set(fap, base.get(fap) + delta);
    Mesh at_moved;
    face.deform(moved, at_moved);
    size_t where = 0;
    const double move = largest_move(at_base, at_moved, bound.mm_per_unit, &where);
    const double scale = bound.per_fapu[static_cast<size_t>(fap - 1)] * std::abs(delta);
    if (scale > 0) worst_ratio = std::max(worst_ratio, (move - kSlack) / scale);
    if (move > kFactor * scale + kSlack) {
      if (++failures <= 8) {
        std::ostringstream out;
        out << "  " << what << ": FAP " << fap << " " << base.get(fap) << " -> "
            << base.get(fap) + delta << " moves vertex " << where << " by " << move << " mm, bound "
            << kFactor * scale + kSlack << " mm\n";
        first_failures += out.str();
      }
    }
  }
  // Every low-level FAP at +-2 and +-8 FAPU (+-2000 AU for angles) about base.
  void around(const FapFrame& base, const std::string& what) {
    Mesh at_base;
    face.deform(base, at_base);
    for (int fap = kFirstLowLevelFap; fap <= kFapCount; ++fap) {
      const bool angle = fap_info(fap).unit == Fapu::kAu;
      for (const double delta : angle ? std::vector<double>{-2000.0, 2000.0}
                                      : std::vector<double>{-8.0, -2.0, 2.0, 8.0}) {
        check(base, at_base, fap, delta, what);
      }
    }
  }
  // fap swept from `from` to `to` in steps of `step` about base: each step checked.
  void sweep(FapFrame base, int fap, double from, double to, double step, const std::string& what) {
    for (double x = from; x <= to; x += step) {
      base.set(fap, x);
      Mesh at_base;
      face.deform(base, at_base);
      check(base, at_base, fap, step, what);
    }
  }
  void expect_within() const {
    EXPECT_EQ(failures, 0) << failures << " perturbations beyond the bound, the first:\n"
                           << first_failures;
    std::printf("largest move / (L_k x |delta|): %.3f (bound %.1f)\n", worst_ratio, kFactor);
  }
};

// Random frames: each FAP uniform within its intra coding range (unidirectional: 0..range).
std::vector<FapFrame> random_frames(int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<FapFrame> frames;
  for (int n = 0; n < count; ++n) {
    FapFrame frame = all_present();
    for (int fap = kFirstLowLevelFap; fap <= kFapCount; ++fap) {
      const double range = fap_info(fap).intra_range;
      std::uniform_real_distribution<double> value(fap_info(fap).unidirectional ? 0.0 : -range,
                                                   range);
      frame.set(fap, std::round(value(rng)));
    }
    frames.push_back(frame);
  }
  return frames;
}

// The sweeps through the rules' thresholds: the lips meeting (the lower lip raised into
// the upper, with the jaw closed and a little open), the tongue thrust out through closed
// and open lips, the lids meeting, and the gaze turned up under a lowered lid.
void threshold_sweeps(Checker& c) {
  FapFrame zero = all_present();
  c.sweep(zero, 5, -200, 300, 4, "lower midlip raised");   // raise_b_midlip
  c.sweep(zero, 4, -300, 300, 4, "upper midlip lowered");  // lower_t_midlip
  FapFrame pressed = zero;
  pressed.set(4, 100);
  c.sweep(pressed, 5, -100, 300, 4, "lower midlip into a lowered upper");
  FapFrame open = zero;
  open.set(3, 150);
  c.sweep(open, 5, -100, 400, 4, "lips meeting, jaw open");
  c.sweep(zero, 45, -200, 1080, 8, "tongue thrust, lips closed");
  c.sweep(open, 45, -200, 1080, 8, "tongue thrust, jaw open");
  FapFrame tongue_out = zero;
  tongue_out.set(45, 700);
  c.sweep(tongue_out, 3, 0, 400, 4, "jaw opening over a thrust tongue");
  c.sweep(tongue_out, 44, -600, 600, 8, "thrust tongue raised");
  c.sweep(tongue_out, 43, -600, 600, 8, "thrust tongue shifted");
  c.sweep(tongue_out, 15, -600, 600, 8, "jaw shifted under a thrust tongue");
  c.sweep(tongue_out, 5, -300, 300, 4, "lips meeting over a thrust tongue");
  FapFrame tongue_open = open;
  tongue_open.set(45, 700);
  c.sweep(tongue_open, 4, -300, 300, 4, "lips closing on a thrust tongue");
  // The lips resting on the teeth (pushed back) while the corners slide them across the
  // ends of the teeth arcs, and the cavity's sideways clamps with the jaw shifted.
  FapFrame pushed = zero;
  pushed.set(16, -500);
  pushed.set(17, -500);
  c.sweep(pushed, 53, -400, 600, 8, "pushed lips stretched over the teeth");
  c.sweep(pushed, 54, -400, 600, 8, "pushed lips stretched over the teeth");
  c.sweep(open, 15, -600, 600, 8, "jaw shifted, mouth open");
  FapFrame open_stretched = open;
  open_stretched.set(53, 300);
  c.sweep(open_stretched, 15, -600, 600, 8, "jaw shifted, a corner stretched out");
  for (const int upper : {19, 20}) {
    FapFrame raised = zero;
    raised.set(upper + 2, 300);
    c.sweep(raised, upper, -300, 1080, 8, "lids meeting");
    FapFrame gaze = zero;
    gaze.set(upper, 400);
    c.sweep(gaze, upper == 19 ? 25 : 26, -60000, 60000, 2000, "gaze under a lowered lid");
  }
}

TEST(Continuity, DefaultFaceMovesWithinTheBound) {
  const std::unique_ptr<Face> face = make_default_face();
  Checker c(*face, bound_of(*face));
  FapFrame zero = all_present();
  c.around(zero, "neutral (lips just touching)");
  for (const FapFrame& frame : random_frames(10, 20261224)) c.around(frame, "random frame");
  threshold_sweeps(c);
  c.expect_within();
}

TEST(Continuity, Candide3MovesWithinTheBound) {
  FAPX_REQUIRE_SHARED_DATA(data);
  const std::unique_ptr<Face> face = load_candide3(data / "faces" / "candide3" / "candide3.wfm");
  Checker c(*face, bound_of(*face));
  c.around(all_present(), "neutral");
  for (const FapFrame& frame : random_frames(4, 7)) c.around(frame, "random frame");
  threshold_sweeps(c);
  c.expect_within();
}

}  // namespace
}  // namespace fapx
