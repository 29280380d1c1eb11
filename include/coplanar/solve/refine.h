#pragma once
// Local refinement beyond the paper (docs/reference.md "Local refinement"):
// from a plane, minimise the reprojection error in pixels -- the
// maximum-likelihood cost under image noise -- over the plane (nx, ny), the
// link lengths, and per frame the in-plane position of the chain's first joint
// and the angle of each link. Levenberg-Marquardt with forward-mode automatic
// derivatives (exact Jacobian) and the per-frame blocks eliminated by the Schur
// complement, so an iteration costs O(frames). Residuals are exact pixels:
// the model's 3D points are projected through Camera's full distortion
// model and compared with the observed (distorted) pixels.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "coplanar/core/camera.h"
#include "coplanar/solve/geometry.h"

namespace coplanar {

struct RefineOptions {
  bool enabled = true;                 // false: keep the GA's plane as is
  int max_iterations = 50;             // LM iterations, >= 1
  double function_tolerance = 1e-10;   // stop when the cost falls by less
                                       // than this fraction in a step
  double parameter_tolerance = 1e-10;  // stop when |step| < this (|x| + this)
  double gradient_tolerance = 1e-12;   // stop when max |J^T r| < this, px^2
  double initial_lambda = 1e-4;        // initial damping, times diag(J^T J)
  // Joint offsets: each joint after the first moves in its own plane,
  // parallel to the first joint's and offset along the normal (markers on
  // the skin beside a joint centre: a lateral knee marker and a medial hip
  // joint centre). The in-plane chain stays rigid; each offset gets a prior
  // of offset_sd first-link lengths.
  bool joint_offsets = false;
  double offset_sd = 0.15;  // first-link lengths, > 0
  // ... and each middle joint's offset from the line between the first and
  // the last joint's (a kink: the knee marker out of line with the hip and
  // ankle markers, which the 3D knee angle reads as flexion) a prior of
  // kink_sd first-link lengths (0.02: 9 mm on a 44 cm thigh, the lateral
  // markers' geometry). Far legs otherwise kept kinks of 2-3 cm, +3-5 deg
  // on the knee near extension.
  double kink_sd = 0.02;  // first-link lengths, > 0
  // Throws InputError naming the bad field and value.
  void Check() const;
};

enum class RefineTermination {
  kFunctionTolerance,   // converged: cost change below function_tolerance
  kParameterTolerance,  // converged: step below parameter_tolerance
  kGradientTolerance,   // converged: gradient below gradient_tolerance
  kMaxIterations,       // max_iterations done
  kNoProgress,          // no step lowered the cost (damping exhausted)
  kSkipped,             // refinement disabled
};
const char* ToString(RefineTermination termination);

struct RefineSummary {
  int iterations = 0;
  int num_residuals = 0;          // 2 per observed marker, 1 per prior term
  int num_parameters = 0;         // free parameters
  double initial_cost = 0.0;      // 1/2 sum of squared residuals, px^2
  double final_cost = 0.0;        // px^2
  double initial_rms_px = 0.0;    // RMS marker reprojection distance, pixels
  double final_rms_px = 0.0;      // pixels (observed markers only)
  double final_prior_cost = 0.0;  // part of final_cost from priors, px^2
  // Gauss-Newton covariance of (nx, ny) scaled by the residual variance
  // (zeros for fixed parameters; NaN when there is no redundancy).
  Eigen::Matrix2d plane_covariance = Eigen::Matrix2d::Zero();
  // Standard deviation of the unit normal's direction, degrees (NaN when
  // there is no redundancy).
  double normal_sd_deg = 0.0;
  RefineTermination termination = RefineTermination::kMaxIterations;
  bool converged() const {
    return termination == RefineTermination::kFunctionTolerance ||
           termination == RefineTermination::kParameterTolerance ||
           termination == RefineTermination::kGradientTolerance;
  }
  std::string BriefReport() const;
};

// An orthonormal frame of the plane n_u . X = 1: `origin` is the foot of the
// perpendicular from the camera centre, e1 = (1, 0, -nx)/sqrt(1 + nx^2) is
// horizontal in the plane, e2 = normal x e1.
struct PlaneFrame {
  Eigen::Vector3d origin, e1, e2, normal;
  static PlaneFrame Of(const Plane& plane);
  // In-plane coordinates of a camera-frame point (projected onto the plane).
  Eigen::Vector2d InPlaneFromCamera(const Eigen::Vector3d& camera) const;
  Eigen::Vector3d CameraFromInPlane(const Eigen::Vector2d& in_plane) const;
};

// A chain of k links in one plane over a window (plane units, D = 1).
struct ChainModel {
  Plane plane;
  // Plane units per reference unit: relates ChainPriors::first_joint_target
  // (e.g. the other leg's waist, in output units) to this plane. Refined
  // only when such targets are given.
  double reference_scale = 1.0;
  // k link lengths in the plane (projected), plane units; the 3D length
  // is LinkLength() when joints are offset.
  std::vector<double> lengths;
  // Offset of joints 1..k along the unit normal from the first joint's
  // plane, plane units (empty = none).
  std::vector<double> offsets;
  std::vector<Eigen::Vector2d> origin;  // per frame: first joint, in-plane
  std::vector<double> angles;           // per frame, k link angles, radians
                                        // from e1 towards e2 (frame-major)
  int num_links() const { return static_cast<int>(lengths.size()); }
  int num_frames() const { return static_cast<int>(origin.size()); }
  // Camera-frame points of one frame's k+1 joints.
  std::vector<Eigen::Vector3d> Points(int frame) const;
  double Offset(int joint) const;     // 0 for joint 0 or without offsets
  double LinkLength(int link) const;  // 3D length, plane units
};

// Observed pixels of a chain's joints, frame-major. `visible` marks the
// detected markers (empty = all); hidden ones have no residual.
struct ChainPixels {
  int num_joints = 0;
  std::vector<Eigen::Vector2d> pixels;
  std::vector<unsigned char> visible;  // per pixel; empty = all visible
  int num_frames() const {
    return num_joints > 0 ? static_cast<int>(pixels.size()) / num_joints : 0;
  }
  const Eigen::Vector2d& pixel(int frame, int joint) const {
    return pixels[static_cast<size_t>(frame) * num_joints + joint];
  }
  bool Visible(int frame, int joint) const {
    return visible.empty() ||
           visible[static_cast<size_t>(frame) * num_joints + joint] != 0;
  }
};

// Soft priors for frames where markers are hidden (all optional). Each
// prior residual is (value - target) / sd * pixel_sd, so one prior standard
// deviation weighs as much as pixel_sd pixels of reprojection error.
struct ChainPriors {
  // Per frame (empty or NaN = none): a camera-frame point in reference
  // units. The chain's first joint is pulled towards the foot of the
  // perpendicular from reference_scale * point onto the plane -- for a
  // hidden waist, the other leg's waist: both hips lie on a line along the
  // legs' (parallel) plane normal. reference_scale is then refined.
  std::vector<Eigen::Vector3d> first_joint_target;
  // Per frame (empty or NaN = the plane's normal): a direction, camera
  // frame (normalised here) -- the other leg's plane normal. The line then
  // runs along first_joint_axis_weight * axis + (1 - weight) * this plane's
  // unit normal (the pelvis's lateral axis between the legs' normals), and
  // the target is where the line through reference_scale * point meets the
  // plane, so it turns less with this plane's (possibly poorly determined)
  // normal. Ignored where the line is more than 60 deg from the normal.
  std::vector<Eigen::Vector3d> first_joint_axis;
  double first_joint_axis_weight = 1.0;  // in [0, 1]
  double first_joint_sd = 0.05;          // plane units (about 0.1 thigh)
  // Per frame and link (frame-major; empty or NaN = none): the link's
  // in-plane angle (ChainModel::angles) is pulled towards it, radians.
  std::vector<double> angle_target;
  double angle_sd_rad = 0.1;  // radians
  // Per angle target (empty or NaN = angle_sd_rad), radians.
  std::vector<double> angle_target_sd;
  double pixel_sd = 0.5;  // pixels
  // With first-joint targets: the first link is as long as this many
  // reference units (the other leg's thigh: legs equally long), i.e.
  // lengths[0] = reference_scale * first_length_reference, with this
  // relative sd. 0 = no such prior.
  double first_length_reference = 0.0;  // reference units
  double first_length_sd = 0.03;        // relative
  bool HasFirstJointTargets() const;
};

// Model from a plane: the rays back-projected onto it, lengths their mean,
// angles and positions from the back-projected points. False when a ray
// misses the plane (infeasible).
bool InitialChainModel(const ChainRays& rays, const Plane& plane,
                       ChainModel* model);

// Refines `model` in place. `constraint` fixes nx and/or ny. `priors`
// (optional) regularise frames with hidden markers.
RefineSummary RefineChain(const ChainPixels& observed, const Camera& camera,
                          PlaneConstraint constraint,
                          const RefineOptions& options, ChainModel* model,
                          const ChainPriors* priors = nullptr);

// Parameter vector [nx, ny, L_1..L_k, per frame (a, b, theta_1..theta_k)].
Eigen::VectorXd ChainParameters(const ChainModel& model);
void SetChainParameters(const Eigen::VectorXd& parameters, ChainModel* model);

// Residuals (reprojected - observed pixels; per frame, per joint u then v)
// and, when `jacobian` is given, their exact derivatives with respect to
// ChainParameters (dense; for tests and diagnostics). False when a point is
// behind the camera.
bool ChainResiduals(const ChainPixels& observed, const Camera& camera,
                    const ChainModel& model, Eigen::VectorXd* residuals,
                    Eigen::MatrixXd* jacobian = nullptr);

}  // namespace coplanar
