#pragma once
// The geometry of the coplanar constraint (docs/reference.md "The geometry";
// Pan & Ma 2000, eqs. 4-13 and Table 1). Points are named by their space:
// `normalised` (undistorted, z = 1), `camera` (3D, x right, y down, z
// forward). A plane is n_u . X = 1 with n_u = (nx, ny, 1): its scale is
// fixed per window (D = 1 / |n_u|), so a plane has two unknowns, and every
// point on it is determined by its ray: X = r / (n_u . r) (eqs. 8/9).
#include <Eigen/Core>
#include <cmath>
#include <string>
#include <vector>

namespace coplanar {

// Which planes the solver may consider (docs/reference.md "Counting").
enum class PlaneConstraint {
  kGeneral,         // nx, ny free
  kFrontoParallel,  // nx = ny = 0: plane parallel to the image plane
  kParallelToY,     // ny = 0: plane contains the camera's Y (down) axis
};
const char* ToString(
    PlaneConstraint constraint);  // general|fronto-parallel|y-parallel
// Throws InputError listing the accepted names.
PlaneConstraint PlaneConstraintFromString(const std::string& name);
// Number of free plane parameters: 2, 0 or 1.
int NumPlaneUnknowns(PlaneConstraint constraint);

// Ray through an undistorted normalised point (x, y): r = (x, y, 1).
inline Eigen::Vector3d RayFromNormalised(const Eigen::Vector2d& normalised) {
  return {normalised.x(), normalised.y(), 1.0};
}

// The plane n_u . X = 1, n_u = (nx, ny, 1) (paper eq. 6 with D fixed).
struct Plane {
  double nx = 0.0;  // dimensionless
  double ny = 0.0;  // dimensionless

  Eigen::Vector3d ScaledNormal() const { return {nx, ny, 1.0}; }  // n_u
  Eigen::Vector3d UnitNormal() const;  // n_u / |n_u|, z > 0
  double Distance() const;             // D = 1 / |n_u|, plane units
  // The plane whose orthographic image is the same: (-nx, -ny).
  Plane Mirror() const { return {-nx, -ny}; }
  // Unit normal -> plane; requires normal.z() > 0.
  static Plane FromNormal(const Eigen::Vector3d& normal);
};

// Angle between two planes' unit normals, degrees (0..180).
double AngleBetweenDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b);
double AngleBetweenDeg(const Plane& a, const Plane& b);

// Rays meeting the plane at less than this angle count as edge-on.
constexpr double kDefaultMinRayPlaneAngleDeg = 1.0;

// X = r / (n_u . r). False (and X untouched) when the plane is behind the
// camera along r or seen edge-on (ray-plane angle < min_angle_deg).
bool IntersectRayPlane(const Plane& plane, const Eigen::Vector3d& ray,
                       Eigen::Vector3d* camera,
                       double min_angle_deg = kDefaultMinRayPlaneAngleDeg);

// A chain of joints j0 - j1 - ... - jk (k links) over the frames of one
// window: ray(frame, joint), frame-major.
struct ChainRays {
  int num_joints = 0;
  std::vector<Eigen::Vector3d> rays;
  // Per ray (frame-major): whether its marker was detected; empty = all.
  // Rays of hidden markers are ignored (their values are unused).
  std::vector<unsigned char> visible;

  bool Visible(int frame, int joint) const {
    return visible.empty() ||
           visible[static_cast<size_t>(frame) * num_joints + joint] != 0;
  }

  int num_links() const { return num_joints > 0 ? num_joints - 1 : 0; }
  int num_frames() const {
    return num_joints > 0 ? static_cast<int>(rays.size()) / num_joints : 0;
  }
  const Eigen::Vector3d& ray(int frame, int joint) const {
    return rays[static_cast<size_t>(frame) * num_joints + joint];
  }
};

// Depths z of the chain's points on the plane (z = 1 / (n_u . r)),
// frame-major; false when a ray is infeasible.
bool DepthsOnPlane(const ChainRays& chain, const Plane& plane,
                   std::vector<double>* depths,
                   double min_angle_deg = kDefaultMinRayPlaneAngleDeg);

// Link lengths L(frame, link) of the chain's points on the plane
// (eqs. 4/5), frame-major, plane units; false when a ray is infeasible.
bool LinkLengthsOnPlane(const ChainRays& chain, const Plane& plane,
                        std::vector<double>* lengths,
                        double min_angle_deg = kDefaultMinRayPlaneAngleDeg);

// The rigidity criterion xi2 (eq. 12), scale-free: the mean over links of
// var(L_j) / mean(L_j)^2 over frames j. +inf when the plane is infeasible.
// With a visibility mask a link counts the frames where both its ends are
// visible; links seen in fewer than 2 frames are left out (+inf when none
// is left).
double LengthCriterion(const ChainRays& chain, const Plane& plane,
                       double min_angle_deg = kDefaultMinRayPlaneAngleDeg);

// The rigidity criterion for free depths (X = depth * r, frame-major).
double LengthCriterion(const ChainRays& chain,
                       const std::vector<double>& depths);

// The coplanarity criterion xi1 (eqs. 10/11) with free depths: the mean over
// points of the squared distance from the plane in units of D,
// (n_u . X - 1)^2. Zero when every depth comes from the plane.
double CoplanarityCriterion(const ChainRays& chain,
                            const std::vector<double>& depths,
                            const Plane& plane);

// xi = alpha xi1 + beta xi2 (eq. 13).
inline double CombinedCriterion(double xi1, double xi2, double alpha,
                                double beta) {
  return alpha * xi1 + beta * xi2;
}

// Fast xi2 for the genetic search: the chain's rays are copied once, each
// call costs O(frames x joints) with no allocation. Not thread-safe.
class LengthCriterionEvaluator {
 public:
  explicit LengthCriterionEvaluator(
      const ChainRays& chain,
      double min_angle_deg = kDefaultMinRayPlaneAngleDeg);
  double operator()(const Plane& plane) const;
  int num_frames() const { return frames_; }

 private:
  int joints_ = 0;
  int frames_ = 0;
  std::vector<double> x_, y_, norm_;    // per ray (z = 1)
  std::vector<unsigned char> visible_;  // per ray; empty = all
  std::vector<int> link_frames_;        // per link: frames seen
  double sin_min_ = 0.0;
};

// Counting (paper Table 1) for a chain of k links over n frames in one plane.
// Unknowns: the depths of the (k+1) n points less one for the free scale,
// plus the plane's free parameters (2, 1 or 0). Equations: coplanarity
// (k+1) n - 1 (every point at the same n_u . X, D eliminated) plus rigidity
// k (n - 1) (each link as long as in the first frame). k = 1 gives 2n+1
// unknowns vs 3n-2 equations (3 frames: finitely many solutions, 4: unique);
// k = 2 gives 3n+1 vs 5n-3. With `per_frame_plane` every frame has its own
// plane (2 parameters a frame, coplanarity k per frame).
struct EquationCount {
  int unknowns = 0;
  int equations = 0;
  // Equations >= unknowns: finitely many solutions (generically).
  bool finite() const { return equations >= unknowns; }
  // Equations > unknowns: over-determined, a unique solution (generically).
  bool unique() const { return equations > unknowns; }
};
EquationCount CountUnknownsAndEquations(int num_links, int num_frames,
                                        PlaneConstraint constraint,
                                        bool per_frame_plane = false);
// Smallest number of frames with finitely many / a unique solution; -1 when
// no number of frames is enough (searched up to 1000).
int MinFramesForFiniteSolutions(int num_links, PlaneConstraint constraint,
                                bool per_frame_plane = false);
int MinFramesForUniqueSolution(int num_links, PlaneConstraint constraint,
                               bool per_frame_plane = false);

// The least-squares plane through 3D points: their centroid, the unit
// normal of least spread (sign arbitrary) and the RMS distance of the
// points from the plane (their units). Fewer than 3 points: normal NaN.
struct FittedPlane {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::Constant(NAN);
  double rms_distance = NAN;
};
FittedPlane FitPlane(const std::vector<Eigen::Vector3d>& points);

}  // namespace coplanar
