// Recorded motion (TRC/C3D) as walker poses: markers mapped to waist (the
// lateral hip over the greater trochanter, or the hip joint centre), knee
// and ankle, resampled to the clip's frame rate, scaled
// to the requested thigh length and turned to the requested walking
// direction in front of the camera.
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

#include "coplanar/core/error.h"
#include "coplanar/core/progress.h"
#include "coplanar/synth/mocap.h"
#include "synth_internal.h"

namespace coplanar::synth_internal {
namespace {

const double kNaN = std::nan("");
using Series = std::vector<Eigen::Vector3d>;

std::string Join(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

// Index of the first candidate present, -1 if none.
int FindAny(const MocapData& d, const std::vector<std::string>& names) {
  for (const auto& n : names) {
    const int i = d.Find(n);
    if (i >= 0) return i;
  }
  return -1;
}

Series Column(const MocapData& d, int index) {
  Series s(d.num_frames(), Eigen::Vector3d::Constant(kNaN));
  if (index < 0) return s;
  for (int f = 0; f < d.num_frames(); ++f) s[f] = d.points[f][index];
  return s;
}

// Fills gaps of at most `max_gap` samples by linear interpolation; returns
// the number of samples filled.
int FillGaps(Series* s, int max_gap) {
  int filled = 0;
  const int n = static_cast<int>(s->size());
  int last = -1;
  for (int i = 0; i < n; ++i) {
    if (!(*s)[i].allFinite()) continue;
    if (last >= 0 && i - last > 1 && i - last - 1 <= max_gap) {
      for (int k = last + 1; k < i; ++k) {
        const double t = double(k - last) / (i - last);
        (*s)[k] = (1 - t) * (*s)[last] + t * (*s)[i];
        ++filled;
      }
    }
    last = i;
  }
  return filled;
}

Eigen::Vector3d Sample(const Series& s, double index) {
  const int n = static_cast<int>(s.size());
  const int i0 = std::clamp(static_cast<int>(std::floor(index)), 0, n - 1);
  const int i1 = std::min(i0 + 1, n - 1);
  const double t = std::clamp(index - i0, 0.0, 1.0);
  return (1 - t) * s[i0] + t * s[i1];
}

struct LegSeries {
  Series hip, knee, ankle, heel, toe;
};

struct PelvisMarkers {
  int r_asis, l_asis, sacrum, r_psis, l_psis;  // -1 when absent
};

// Each leg's waist from the pelvis markers: the hip joint centre, moved out
// to the lateral hip (waist_at_trochanter).
void WaistsFromPelvis(const MocapData& data, const MocapOptions& mo,
                      const PelvisMarkers& pelvis,
                      std::array<LegSeries, 2>& legs) {
  const std::string& path = mo.path;
  const int r_asis = pelvis.r_asis, l_asis = pelvis.l_asis,
            sacrum = pelvis.sacrum, r_psis = pelvis.r_psis,
            l_psis = pelvis.l_psis;
  const char* side_names[2] = {"right", "left"};

  // Hip joint centres (Bell et al. 1990) in the pelvis frame: origin at
  // the ASIS midpoint, x anterior, y up, z right; IAD = inter-ASIS
  // distance: (-0.19, -0.30, +/-0.36) IAD.
  const Series ra = Column(data, r_asis), la = Column(data, l_asis);
  const Series sa = Column(data, sacrum), rp = Column(data, r_psis),
               lp = Column(data, l_psis);
  Series hjc[2] = {Series(data.num_frames()), Series(data.num_frames())};
  for (int f = 0; f < data.num_frames(); ++f) {
    const Eigen::Vector3d back =
        sacrum >= 0 ? sa[f] : Eigen::Vector3d(0.5 * (rp[f] + lp[f]));
    const Eigen::Vector3d origin = 0.5 * (ra[f] + la[f]);
    const double iad = (ra[f] - la[f]).norm();
    Eigen::Vector3d z = (ra[f] - la[f]).normalized();
    Eigen::Vector3d x = origin - back;
    x = (x - x.dot(z) * z).normalized();
    const Eigen::Vector3d y = z.cross(x);
    for (int leg = 0; leg < 2; ++leg) {
      const double side = leg == 0 ? 1.0 : -1.0;
      hjc[leg][f] = origin + iad * (-0.19 * x - 0.30 * y + side * 0.36 * z);
    }
  }
  // The marker protocol puts the waist marker on the lateral hip (over
  // the greater trochanter), a skin marker like the lateral knee and
  // ankle ones. Virtual trochanter: the hip joint centre moved along
  // the femur's medio-lateral axis (medial -> lateral knee marker, made
  // perpendicular to the femur's long axis, hip centre -> knee centre)
  // by the lateral knee marker's mean offset from the knee centre (half
  // the knee width), so the marker moves with the thigh as a skin
  // marker does.
  for (int leg = 0; leg < 2 && mo.waist_at_trochanter; ++leg) {
    const std::string P = leg == 0 ? "R" : "L";
    const int medial =
        FindAny(data, {P + ".Knee.Medial", P + "MKNE", P + "KneeMedial",
                       P + ".Knee.Med", P + "MFC"});
    const std::string& waist_name = leg == 0 ? mo.right_waist : mo.left_waist;
    if (!waist_name.empty()) continue;
    if (medial < 0) {
      Warn(path + ": no medial knee marker for the " + side_names[leg] +
           " leg; its waist is the hip joint centre (medial), not the "
           "lateral hip");
      continue;
    }
    const Series med = Column(data, medial);
    const Series& lat = legs[leg].knee;
    double sum = 0.0;
    int count = 0;
    for (int f = 0; f < data.num_frames(); ++f) {
      if (!med[f].allFinite() || !lat[f].allFinite()) continue;
      sum += 0.5 * (lat[f] - med[f]).norm();
      ++count;
    }
    if (count == 0) continue;
    const double offset = sum / count;
    for (int f = 0; f < data.num_frames(); ++f) {
      const Eigen::Vector3d& h = hjc[leg][f];
      if (!med[f].allFinite() || !lat[f].allFinite() || !h.allFinite()) {
        hjc[leg][f] = Eigen::Vector3d::Constant(kNaN);
        continue;
      }
      const Eigen::Vector3d centre = 0.5 * (lat[f] + med[f]);
      const Eigen::Vector3d along = (centre - h).normalized();
      Eigen::Vector3d ml = lat[f] - med[f];
      ml -= ml.dot(along) * along;
      hjc[leg][f] = h + offset * ml.normalized();
    }
  }
  if (mo.right_waist.empty()) legs[0].hip = hjc[0];
  if (mo.left_waist.empty()) legs[1].hip = hjc[1];
}

// The recording's markers for each leg's waist, knee, ankle, heel and toe:
// named by the options or found among the usual Plug-in Gait / CAST /
// Helen Hayes labels; the waist is the lateral hip (virtual trochanter)
// from the hip joint centre when the pelvis markers allow.
void MapMarkersToJoints(const MocapData& data, const MocapOptions& mo,
                        std::array<LegSeries, 2>& legs) {
  const std::string& path = mo.path;
  auto required = [&](const std::string& given,
                      const std::vector<std::string>& auto_names,
                      const std::string& what, const std::string& flag) {
    if (!given.empty()) {
      const int i = data.Find(given);
      if (i < 0)
        ThrowInputError(path, "no marker named '" + given + "' (" + flag + ")");
      return i;
    }
    const int i = FindAny(data, auto_names);
    if (i < 0) {
      ThrowInputError(path, "no marker for the " + what + " (tried " +
                                Join(auto_names) + "); name one with " + flag);
    }
    return i;
  };
  const int r_asis = FindAny(data, {"R.ASIS", "RASI", "RASIS"});
  const int l_asis = FindAny(data, {"L.ASIS", "LASI", "LASIS"});
  const int sacrum = FindAny(data, {"V.Sacral", "SACR", "Sacrum", "S1"});
  const int r_psis = FindAny(data, {"R.PSIS", "RPSI", "RPSIS"});
  const int l_psis = FindAny(data, {"L.PSIS", "LPSI", "LPSIS"});
  const bool pelvis_ok = r_asis >= 0 && l_asis >= 0 &&
                         (sacrum >= 0 || (r_psis >= 0 && l_psis >= 0));
  const char* side_names[2] = {"right", "left"};
  for (int leg = 0; leg < 2; ++leg) {
    const std::string P = leg == 0 ? "R" : "L";
    const std::string flag_prefix = std::string("--") + side_names[leg] + "-";
    const std::string& knee_name = leg == 0 ? mo.right_knee : mo.left_knee;
    const std::string& ankle_name = leg == 0 ? mo.right_ankle : mo.left_ankle;
    const std::string& waist_name = leg == 0 ? mo.right_waist : mo.left_waist;
    const int knee = required(
        knee_name,
        {P + ".Knee", P + "KNE", P + "Knee", P + ".Knee.Lateral", P + "LKNE"},
        std::string(side_names[leg]) + " knee", flag_prefix + "knee");
    const int ankle = required(
        ankle_name,
        {P + ".Ankle", P + "ANK", P + "Ankle", P + ".Ankle.Lateral",
         P + ".Malleolus", P + "LMAL"},
        std::string(side_names[leg]) + " ankle", flag_prefix + "ankle");
    legs[leg].knee = Column(data, knee);
    legs[leg].ankle = Column(data, ankle);
    legs[leg].heel = Column(
        data, FindAny(data, {P + ".Heel", P + "HEE", P + "Heel", P + "CAL"}));
    legs[leg].toe = Column(
        data, FindAny(data, {P + ".Toe", P + "TOE", P + "Toe", P + "MT2"}));
    if (!waist_name.empty()) {
      legs[leg].hip =
          Column(data, required(waist_name, {}, "", flag_prefix + "waist"));
    } else if (!pelvis_ok) {
      const int w = required("",
                             {P + ".GTR", P + "GTR", P + ".Trochanter",
                              P + ".Hip", P + "HIP", P + ".ASIS", P + "ASI"},
                             std::string(side_names[leg]) + " waist",
                             flag_prefix + "waist");
      std::string lower = data.labels[w];
      for (char& c : lower)
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      if (lower.find("asi") != std::string::npos) {
        Warn(path + ": no sacrum/PSIS markers for a hip joint centre; using " +
             data.labels[w] + " as the " + side_names[leg] +
             " waist (thigh length will vary)");
      }
      legs[leg].hip = Column(data, w);
    }
  }
  if ((mo.right_waist.empty() || mo.left_waist.empty()) && pelvis_ok) {
    WaistsFromPelvis(data, mo, {r_asis, l_asis, sacrum, r_psis, l_psis}, legs);
  }
}

// The longest run of recorded frames (from start_s) where every joint of
// both legs is present, after short gaps are filled.
struct UsableSpan {
  int first = -1, length = 0;
  bool feet = false;  // heel and toe markers present throughout
};

UsableSpan FindUsableSpan(const MocapData& data, const MocapOptions& mo,
                          std::array<LegSeries, 2>& legs) {
  const std::string& path = mo.path;
  const int max_gap =
      std::max(1, static_cast<int>(std::lround(0.1 * data.rate_hz)));
  int filled = 0;
  for (LegSeries& l : legs) {
    for (Series* s : {&l.hip, &l.knee, &l.ankle, &l.heel, &l.toe})
      filled += FillGaps(s, max_gap);
  }
  if (filled > 0) {
    Warn(path + ": filled " + std::to_string(filled) +
         " missing samples (gaps up to " + std::to_string(max_gap) +
         ") by linear interpolation");
  }
  const int first_allowed =
      static_cast<int>(std::ceil(mo.start_s * data.rate_hz - 1e-9));
  int best_a = -1, best_len = 0;
  for (int f = first_allowed, run = 0; f <= data.num_frames(); ++f) {
    const bool ok = f < data.num_frames() && legs[0].hip[f].allFinite() &&
                    legs[0].knee[f].allFinite() &&
                    legs[0].ankle[f].allFinite() &&
                    legs[1].hip[f].allFinite() && legs[1].knee[f].allFinite() &&
                    legs[1].ankle[f].allFinite();
    if (ok) {
      ++run;
    } else {
      if (run > best_len) best_len = run, best_a = f - run;
      run = 0;
    }
  }
  if (best_len < 2) {
    ThrowInputError(path,
                    "no span of frames where waist, knee and ankle of both "
                    "legs are all present");
  }
  const bool feet = [&] {
    for (int f = best_a; f < best_a + best_len; ++f) {
      for (const LegSeries& l : legs) {
        if (!l.heel[f].allFinite() || !l.toe[f].allFinite()) return false;
      }
    }
    return true;
  }();
  UsableSpan span;
  span.first = best_a;
  span.length = best_len;
  span.feet = feet;
  return span;
}

// The lab's vertical (from the legs, snapped to an axis within 30 deg) and
// the walking direction (the pelvis's travel, or across the hips when
// walking in place).
struct LabAxes {
  Eigen::Vector3d up, forward, right;
};

LabAxes FindLabAxes(const std::array<LegSeries, 2>& legs,
                    const UsableSpan& span) {
  const int best_a = span.first, best_len = span.length;
  Eigen::Vector3d down_sum = Eigen::Vector3d::Zero();
  for (int f = best_a; f < best_a + best_len; ++f) {
    for (const LegSeries& l : legs) down_sum += l.ankle[f] - l.hip[f];
  }
  Eigen::Vector3d up = -down_sum.normalized();
  int axis;
  if (up.cwiseAbs().maxCoeff(&axis) > std::cos(30 * M_PI / 180)) {
    const double sign = up[axis] > 0 ? 1.0 : -1.0;
    up = Eigen::Vector3d::Zero();
    up[axis] = sign;  // the lab's vertical axis
  }
  auto pelvis_at = [&](int f) {
    return Eigen::Vector3d(0.5 * (legs[0].hip[f] + legs[1].hip[f]));
  };
  Eigen::Vector3d travel = pelvis_at(best_a + best_len - 1) - pelvis_at(best_a);
  travel -= travel.dot(up) * up;
  Eigen::Vector3d forward;
  if (travel.norm() > 0.3) {
    forward = travel.normalized();
  } else {
    // Walking in place (treadmill): forward = up x (right hip - left hip).
    Eigen::Vector3d across = Eigen::Vector3d::Zero();
    for (int f = best_a; f < best_a + best_len; ++f)
      across += legs[0].hip[f] - legs[1].hip[f];
    forward = up.cross(across);
    forward -= forward.dot(up) * up;
    forward.normalize();
  }
  return {up, forward, forward.cross(up)};
}

}  // namespace

std::vector<SynthPose> MocapPoses(const SynthOptions& options) {
  const MocapOptions& mo = options.mocap;
  const MocapData data = ReadMocap(mo.path);
  const std::string& path = mo.path;
  if (data.num_frames() < 2)
    ThrowInputError(path, "needs at least 2 frames of motion");
  std::array<LegSeries, 2> legs;
  MapMarkersToJoints(data, mo, legs);
  const UsableSpan span = FindUsableSpan(data, mo, legs);
  const int best_a = span.first, best_len = span.length;
  const bool feet = span.feet;
  const double span_s = (best_len - 1) / data.rate_hz;
  const int available =
      static_cast<int>(std::floor(span_s * options.fps + 1e-9)) + 1;
  int n = options.NumFrames() > 0 ? options.NumFrames() : available;
  if (n > available) {
    Warn(path + ": the recording has " + std::to_string(available) +
         " frames at " + std::to_string(options.fps).substr(0, 5) +
         " fps with all joints present; clip has " + std::to_string(available));
    n = available;
  }
  Info(path + ": using recorded frames " + std::to_string(best_a) + ".." +
       std::to_string(best_a + best_len - 1) + " of " +
       std::to_string(data.num_frames()));

  const LabAxes lab = FindLabAxes(legs, span);
  const Eigen::Vector3d &up = lab.up, &forward = lab.forward,
                        &right = lab.right;

  // --- scale ---
  double thigh_sum = 0;
  int thigh_n = 0;
  for (int k = 0; k < n; ++k) {  // over the clip's frames, as resampled
    const double index = best_a + k / options.fps * data.rate_hz;
    for (const LegSeries& l : legs) {
      thigh_sum += (Sample(l.knee, index) - Sample(l.hip, index)).norm(),
          ++thigh_n;
    }
  }
  const double recorded_thigh = thigh_sum / thigh_n;
  const double scale =
      mo.scale_to_thigh ? options.thigh_length_m / recorded_thigh : 1.0;

  // --- placement ---
  const double mid_index = best_a + 0.5 * (n - 1) / options.fps * data.rate_hz;
  const Eigen::Vector3d centre =
      0.5 * (Sample(legs[0].hip, mid_index) + Sample(legs[1].hip, mid_index));
  double floor_up = 1e18;  // lowest foot point (up), relative to centre
  for (int f = best_a; f < best_a + best_len; ++f) {
    for (const LegSeries& l : legs) {
      if (feet) {
        floor_up = std::min({floor_up, (l.heel[f] - centre).dot(up),
                             (l.toe[f] - centre).dot(up)});
      } else {
        floor_up =
            std::min(floor_up, (l.ankle[f] - centre).dot(up) - 0.07 / scale);
      }
    }
  }
  const WalkerAxes axes = AxesFor(options);
  const Eigen::Vector3d base(options.lateral_offset_m, FloorY(options),
                             options.distance_m);
  auto to_world = [&](const Eigen::Vector3d& lab) {
    const Eigen::Vector3d rel = lab - centre;
    return Eigen::Vector3d(base + scale * (rel.dot(forward) * axes.forward +
                                           (rel.dot(up) - floor_up) * axes.up +
                                           rel.dot(right) * axes.right));
  };
  const Eigen::Matrix3d camera_from_world = CameraFromWorld(options);
  const double body =
      options.thigh_length_m / 0.44;  // torso size follows the legs
  std::vector<SynthPose> poses(n);
  for (int k = 0; k < n; ++k) {
    const double index = best_a + k / options.fps * data.rate_hz;
    SynthPose& pose = poses[k];
    pose.legs.resize(2);
    for (int leg = 0; leg < 2; ++leg) {
      SynthPose::Leg& l = pose.legs[leg];
      l.hip = to_world(Sample(legs[leg].hip, index));
      l.knee = to_world(Sample(legs[leg].knee, index));
      l.ankle = to_world(Sample(legs[leg].ankle, index));
      if (feet) {
        l.heel = to_world(Sample(legs[leg].heel, index));
        l.toe = to_world(Sample(legs[leg].toe, index));
      } else {
        l.heel = l.ankle - 0.07 * axes.up - 0.05 * axes.forward;
        l.toe = l.heel + 0.25 * axes.forward;
      }
    }
    pose.pelvis = 0.5 * (pose.legs[0].hip + pose.legs[1].hip);
    Eigen::Vector3d r = pose.legs[0].hip - pose.legs[1].hip;
    r -= r.dot(axes.up) * axes.up;
    pose.walker_right =
        r.norm() > 1e-6 ? Eigen::Vector3d(r.normalized()) : axes.right;
    pose.walker_forward = axes.up.cross(pose.walker_right).normalized();
    pose.torso_top =
        pose.pelvis + body * 0.50 * axes.up + 0.03 * pose.walker_forward;
    pose.head = pose.torso_top + body * 0.21 * axes.up;
    ToCamera(camera_from_world, &pose);
  }
  return poses;
}

}  // namespace coplanar::synth_internal
