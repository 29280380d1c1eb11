// Rendering of synthetic frames: a static textured background (wall, floor,
// optional distractors) rendered once per clip, the walker drawn per frame
// in painter's order, lens blur, light fall-off, sensor noise.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

#include "coplanar/core/error.h"
#include "synth_internal.h"

namespace coplanar {
using namespace synth_internal;

namespace {

constexpr int kNoiseFields = 2;
constexpr int kNoisePadRows = 16;
constexpr int kNoisePadCols = 48;  // bytes (16 pixels)

// Smooth value noise in [0, 1] from a seeded lattice hash.
class ValueNoise {
 public:
  explicit ValueNoise(std::uint64_t seed) : seed_(Mix(seed ^ 0x5EEDull)) {}
  double operator()(double x, double y) const {
    const double fx = std::floor(x), fy = std::floor(y);
    const long ix = static_cast<long>(fx), iy = static_cast<long>(fy);
    double tx = x - fx, ty = y - fy;
    tx = tx * tx * (3 - 2 * tx);
    ty = ty * ty * (3 - 2 * ty);
    const double a = Lattice(ix, iy), b = Lattice(ix + 1, iy);
    const double c = Lattice(ix, iy + 1), d = Lattice(ix + 1, iy + 1);
    return (a + (b - a) * tx) + ((c + (d - c) * tx) - (a + (b - a) * tx)) * ty;
  }
  double Octaves(double x, double y, int octaves) const {
    double sum = 0, amp = 0.5, norm = 0;
    for (int o = 0; o < octaves; ++o) {
      sum += amp * (*this)(x, y);
      norm += amp;
      x *= 2.03, y *= 2.03;
      amp *= 0.5;
    }
    return sum / norm;
  }

 private:
  double Lattice(long x, long y) const {
    const std::uint64_t h =
        Mix(seed_ ^ (static_cast<std::uint64_t>(x) * 0x9E3779B1ull) ^
            (static_cast<std::uint64_t>(y) * 0x85EBCA77C2B2AE63ull));
    return (h >> 11) * (1.0 / 9007199254740992.0);
  }
  std::uint64_t seed_;
};

cv::Vec3b ToPixel(double b, double g, double r) {
  return cv::Vec3b(cv::saturate_cast<uchar>(b), cv::saturate_cast<uchar>(g),
                   cv::saturate_cast<uchar>(r));
}

cv::Scalar Paint(const LegMarkers& leg) {
  return cv::Scalar(leg.paint_b, leg.paint_g, leg.paint_r);
}

// Anti-aliased filled disc: exact coverage inside and outside, 8x8
// supersampling on the edge, so the coverage centroid is the centre.
void DrawMarkerDisc(cv::Mat& img, const Eigen::Vector2d& c, double r,
                    const cv::Scalar& colour) {
  if (!std::isfinite(c.x()) || !std::isfinite(c.y()) || !(r > 0)) return;
  constexpr int kSub = 8;
  const double edge = 0.7072;  // half a pixel diagonal
  const int x0 = std::max(0, static_cast<int>(std::floor(c.x() - r - 1)));
  const int x1 =
      std::min(img.cols - 1, static_cast<int>(std::ceil(c.x() + r + 1)));
  const int y0 = std::max(0, static_cast<int>(std::floor(c.y() - r - 1)));
  const int y1 =
      std::min(img.rows - 1, static_cast<int>(std::ceil(c.y() + r + 1)));
  const double r2 = r * r;
  for (int y = y0; y <= y1; ++y) {
    cv::Vec3b* row = img.ptr<cv::Vec3b>(y);
    for (int x = x0; x <= x1; ++x) {
      const double dx = x - c.x(), dy = y - c.y();
      const double d = std::sqrt(dx * dx + dy * dy);
      double a;
      if (d <= r - edge) {
        a = 1.0;
      } else if (d >= r + edge) {
        continue;
      } else {
        int inside = 0;
        for (int sy = 0; sy < kSub; ++sy) {
          const double py = dy + (sy + 0.5) / kSub - 0.5;
          for (int sx = 0; sx < kSub; ++sx) {
            const double px = dx + (sx + 0.5) / kSub - 0.5;
            inside += px * px + py * py <= r2;
          }
        }
        a = inside / static_cast<double>(kSub * kSub);
        if (a <= 0) continue;
      }
      cv::Vec3b& p = row[x];
      for (int k = 0; k < 3; ++k) {
        p[k] = cv::saturate_cast<uchar>(p[k] * (1 - a) + colour[k] * a);
      }
    }
  }
}

constexpr int kShift = 4;  // OpenCV sub-pixel bits
cv::Point Fixed(const Eigen::Vector2d& p) {
  return cv::Point(static_cast<int>(std::lround(p.x() * (1 << kShift))),
                   static_cast<int>(std::lround(p.y() * (1 << kShift))));
}
int FixedRadius(double r) {
  return std::max(1, static_cast<int>(std::lround(r * (1 << kShift))));
}

bool Finite(const Eigen::Vector2d& p) {
  return std::isfinite(p.x()) && std::isfinite(p.y()) &&
         std::abs(p.x()) < 1e6 && std::abs(p.y()) < 1e6;
}

void DrawPrim(cv::Mat& img, const Prim& prim, const cv::Scalar& colour) {
  switch (prim.kind) {
    case Prim::Kind::kMarker:
      DrawMarkerDisc(img, prim.a, prim.ra, colour);
      break;
    case Prim::Kind::kDisc:
      if (!Finite(prim.a)) return;
      cv::circle(img, Fixed(prim.a), FixedRadius(prim.ra), colour, cv::FILLED,
                 cv::LINE_AA, kShift);
      break;
    case Prim::Kind::kCapsule: {
      if (!Finite(prim.a) || !Finite(prim.b)) return;
      cv::circle(img, Fixed(prim.a), FixedRadius(prim.ra), colour, cv::FILLED,
                 cv::LINE_AA, kShift);
      cv::circle(img, Fixed(prim.b), FixedRadius(prim.rb), colour, cv::FILLED,
                 cv::LINE_AA, kShift);
      Eigen::Vector2d d = prim.b - prim.a;
      const double len = d.norm();
      if (len < 1e-6) return;
      const Eigen::Vector2d n(-d.y() / len, d.x() / len);
      cv::Point quad[4] = {
          Fixed(prim.a + prim.ra * n), Fixed(prim.b + prim.rb * n),
          Fixed(prim.b - prim.rb * n), Fixed(prim.a - prim.ra * n)};
      cv::fillConvexPoly(img, quad, 4, colour, cv::LINE_AA, kShift);
      break;
    }
    case Prim::Kind::kPolygon: {
      std::vector<cv::Point> pts;
      for (const auto& p : prim.polygon) {
        if (!Finite(p)) return;
        pts.push_back(Fixed(p));
      }
      if (pts.size() >= 3) {
        cv::fillConvexPoly(img, pts.data(), static_cast<int>(pts.size()),
                           colour, cv::LINE_AA, kShift);
      }
      break;
    }
  }
}

}  // namespace

struct SynthRenderer::Impl {
  SynthOptions options;
  Camera camera;
  std::vector<SynthPose> poses;
  std::vector<std::pair<int, int>> marker_map;
  Clutter clutter;
  cv::Mat gain;                // CV_32F light level per pixel
  cv::Mat bg_lit;              // background with light, before blur
  cv::Mat bg_final;            // bg_lit blurred
  std::vector<cv::Mat> noise;  // CV_8S noise fields (padded)
  double blur_pad = 0;

  void BuildGain() {
    const int w = options.width, h = options.height;
    gain.create(h, w, CV_32F);
    const double cx = 0.5 * (w - 1), cy = 0.5 * (h - 1);
    const double half_diag = std::hypot(cx, cy);
    for (int y = 0; y < h; ++y) {
      float* row = gain.ptr<float>(y);
      for (int x = 0; x < w; ++x) {
        const double rr = std::hypot(x - cx, y - cy) / half_diag;
        const double g =
            options.brightness *
            (1.0 - options.light_gradient *
                       (0.45 * x / std::max(1, w - 1) + 0.55 * rr * rr));
        row[x] = static_cast<float>(std::max(0.0, g));
      }
    }
  }

  void BuildBackground() {
    const int w = options.width, h = options.height;
    ValueNoise noise_fn(options.seed);
    const Eigen::Matrix3d world_from_camera =
        CameraFromWorld(options).transpose();
    const double floor_y = FloorY(options);
    const double wall_z = options.distance_m + 2.0;
    const double tex = options.texture;
    const double stripe_z = options.distance_m + 0.45;
    const LegMarkers& magenta = options.markers.legs.size() > 1
                                    ? options.markers.legs[1]
                                    : options.markers.legs[0];
    cv::Mat bg(h, w, CV_8UC3);
    for (int y = 0; y < h; ++y) {
      cv::Vec3b* row = bg.ptr<cv::Vec3b>(y);
      for (int x = 0; x < w; ++x) {
        const Eigen::Vector3d ray_c((x - camera.cx) / camera.fx,
                                    (y - camera.cy) / camera.fy, 1.0);
        const Eigen::Vector3d ray = world_from_camera * ray_c;
        const double t_wall = ray.z() > 1e-9 ? wall_z / ray.z() : 1e18;
        const double t_floor = ray.y() > 1e-9 ? floor_y / ray.y() : 1e18;
        double b, g, r;
        if (t_floor < t_wall) {
          const Eigen::Vector3d p = t_floor * ray;
          const double n = noise_fn.Octaves(p.x() * 3.0, p.z() * 3.0, 3) - 0.5;
          const double fine = noise_fn(p.x() * 40.0 + 100, p.z() * 40.0) - 0.5;
          // Floor boards: seams every 0.6 m along the walking line's depth.
          const double seam = std::abs(std::remainder(p.z(), 0.6));
          const double seam_dark = seam < 0.01 ? 22.0 : 0.0;
          const double v = 112 + tex * (45 * n + 14 * fine) - seam_dark;
          b = v * 0.96, g = v, r = v * 1.05;
          if (clutter.floor && std::abs(p.z() - stripe_z) < 0.04) {
            b = magenta.paint_b * 0.9, g = magenta.paint_g * 0.9 + 20,
            r = magenta.paint_r * 0.9;
          }
        } else {
          const Eigen::Vector3d p = t_wall * ray;
          const double n =
              noise_fn.Octaves(p.x() * 1.5 + 50, p.y() * 1.5, 4) - 0.5;
          const double fine = noise_fn(p.x() * 60.0, p.y() * 60.0 + 300) - 0.5;
          const double v = 175 + tex * (50 * n + 10 * fine);
          b = v * 0.92, g = v * 0.97, r = v;
          // A skirting board along the floor.
          if (p.y() > floor_y - 0.10) b *= 0.7, g *= 0.7, r *= 0.72;
        }
        row[x] = ToPixel(b, g, r);
      }
    }
    const double f = 0.5 * (camera.fx + camera.fy);
    auto wall_px = [&](double x, double y) {
      const Eigen::Vector3d c =
          CameraFromWorld(options) * Eigen::Vector3d(x, y, wall_z);
      return camera.PixelFromCamera(c);
    };
    const cv::Scalar green = Paint(options.markers.legs[0]);
    const cv::Scalar mag = Paint(magenta);
    if (clutter.poster) {
      // A poster on the wall, left of centre: marker-coloured shapes of
      // several sizes, some of them marker-sized discs.
      const Eigen::Vector2d tl = wall_px(-2.1, floor_y - 1.75);
      const Eigen::Vector2d br = wall_px(-1.1, floor_y - 1.05);
      cv::rectangle(bg, Fixed(tl), Fixed(br), cv::Scalar(225, 232, 238),
                    cv::FILLED, cv::LINE_AA, kShift);
      const double s = (br.x() - tl.x());
      cv::rectangle(bg, Fixed(tl + Eigen::Vector2d(0.08 * s, 0.1 * s)),
                    Fixed(tl + Eigen::Vector2d(0.45 * s, 0.3 * s)), green,
                    cv::FILLED, cv::LINE_AA, kShift);
      cv::circle(bg, Fixed(tl + Eigen::Vector2d(0.7 * s, 0.22 * s)),
                 FixedRadius(0.12 * s), mag, cv::FILLED, cv::LINE_AA, kShift);
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector2d c =
            tl + Eigen::Vector2d((0.15 + 0.22 * k) * s, 0.52 * s);
        DrawMarkerDisc(bg, c, f * options.marker_radius_m / options.distance_m,
                       k % 2 ? mag : green);
      }
    }
    if (clutter.sticker) {
      // A static marker-sized green sticker on the wall at knee height,
      // right of centre, where the walker passes in front of it.
      const Eigen::Vector2d c = wall_px(0.9, floor_y - 0.5);
      DrawMarkerDisc(bg, c, f * options.marker_radius_m / options.distance_m,
                     green);
    }
    cv::Mat lit;
    cv::Mat gain3;
    cv::Mat channels[3] = {gain, gain, gain};
    cv::merge(channels, 3, gain3);
    bg.convertTo(lit, CV_32FC3);
    cv::multiply(lit, gain3, lit);
    lit.convertTo(bg_lit, CV_8UC3);
    Blur(bg_lit, &bg_final);
  }

  void Blur(const cv::Mat& src, cv::Mat* dst) const {
    if (options.blur_sigma_px > 0) {
      cv::GaussianBlur(src, *dst, cv::Size(0, 0), options.blur_sigma_px);
    } else {
      src.copyTo(*dst);
    }
  }

  void BuildNoise() {
    if (!(options.noise_sigma > 0)) return;
    cv::RNG rng(Mix(options.seed ^ 0x4E015Eull));
    for (int k = 0; k < kNoiseFields; ++k) {
      cv::Mat n16(options.height + kNoisePadRows,
                  options.width * 3 + kNoisePadCols, CV_16S);
      rng.fill(n16, cv::RNG::NORMAL, 0.0, options.noise_sigma);
      cv::Mat n8;
      n16.convertTo(n8, CV_8S);
      noise.push_back(n8);
    }
  }

  cv::Mat Render(int frame) const {
    if (frame < 0 || frame >= static_cast<int>(poses.size())) {
      throw std::out_of_range("synth: frame " + std::to_string(frame) +
                              " out of range");
    }
    std::mt19937_64 rng(
        Mix(options.seed ^ Mix(static_cast<std::uint64_t>(frame) + 1)));
    const std::vector<Prim> prims =
        BuildScene(poses[frame], camera, options, marker_map, clutter.shirt);
    // Region the walker covers, grown by the blur kernel.
    const double pad = blur_pad + 2;
    double x0 = 1e18, y0 = 1e18, x1 = -1e18, y1 = -1e18;
    for (const Prim& p : prims) {
      const Eigen::Vector4d b = Bounds(p);
      if (!std::isfinite(b[0]) || !std::isfinite(b[3])) continue;
      x0 = std::min(x0, b[0]), y0 = std::min(y0, b[1]);
      x1 = std::max(x1, b[2]), y1 = std::max(y1, b[3]);
    }
    cv::Mat out = bg_final.clone();
    const int w = options.width, h = options.height;
    const int ix0 = static_cast<int>(std::max(0.0, std::floor(x0 - pad)));
    const int iy0 = static_cast<int>(std::max(0.0, std::floor(y0 - pad)));
    const int ix1 = static_cast<int>(std::min<double>(w, std::ceil(x1 + pad)));
    const int iy1 = static_cast<int>(std::min<double>(h, std::ceil(y1 + pad)));
    if (ix1 > ix0 && iy1 > iy0) {
      // Draw on the unblurred background (border context for the blur).
      const int bx0 = std::max(0, ix0 - static_cast<int>(blur_pad) - 1);
      const int by0 = std::max(0, iy0 - static_cast<int>(blur_pad) - 1);
      const int bx1 = std::min(w, ix1 + static_cast<int>(blur_pad) + 1);
      const int by1 = std::min(h, iy1 + static_cast<int>(blur_pad) + 1);
      const cv::Rect big(bx0, by0, bx1 - bx0, by1 - by0);
      cv::Mat canvas = bg_lit(big).clone();
      const Eigen::Vector2d offset(bx0, by0);
      for (const Prim& p : prims) {
        Prim q = p;
        q.a -= offset, q.b -= offset;
        for (auto& v : q.polygon) v -= offset;
        // Light level at the primitive (constant across it).
        const Eigen::Vector2d at = p.a;
        const int gx =
            std::clamp(static_cast<int>(std::lround(at.x())), 0, w - 1);
        const int gy =
            std::clamp(static_cast<int>(std::lround(at.y())), 0, h - 1);
        const double g = Finite(at) ? gain.at<float>(gy, gx) : 1.0;
        cv::Scalar colour = p.colour;
        if (p.kind == Prim::Kind::kMarker) {
          const LegMarkers& leg = options.markers.legs[LegOfMarker(p.marker)];
          colour = Paint(leg);
        }
        DrawPrim(canvas, q, colour * g);
      }
      cv::Mat blurred;
      Blur(canvas, &blurred);
      const cv::Rect inner(ix0 - bx0, iy0 - by0, ix1 - ix0, iy1 - iy0);
      blurred(inner).copyTo(out(cv::Rect(ix0, iy0, ix1 - ix0, iy1 - iy0)));
    }
    if (options.flicker > 0) {
      std::normal_distribution<double> flick(1.0, options.flicker);
      const double factor = std::clamp(flick(rng), 0.2, 2.0);
      out.convertTo(out, -1, factor);
    }
    if (!noise.empty()) {
      const int k = static_cast<int>(rng() % noise.size());
      const int oy = static_cast<int>(rng() % kNoisePadRows);
      const int ox = static_cast<int>(rng() % kNoisePadCols);
      const cv::Mat& field = noise[k];
      for (int y = 0; y < h; ++y) {
        uchar* row = out.ptr<uchar>(y);
        const schar* n = field.ptr<schar>(y + oy) + ox;
        for (int x = 0; x < 3 * w; ++x) {
          const int v = row[x] + n[x];
          row[x] = static_cast<uchar>(v < 0 ? 0 : v > 255 ? 255 : v);
        }
      }
    }
    return out;
  }

  int LegOfMarker(int marker) const {
    // marker_map holds pose leg indices (0 right, 1 left); find the marker
    // set's leg with that name.
    const int pose_leg = marker_map[marker].first;
    const std::string name = pose_leg == 0 ? "right" : "left";
    for (size_t i = 0; i < options.markers.legs.size(); ++i) {
      if (options.markers.legs[i].name == name) return static_cast<int>(i);
    }
    return 0;
  }
};

std::vector<std::pair<int, int>> SynthMarkerMap(const SynthOptions& options);

SynthRenderer::SynthRenderer(const SynthTruth& truth,
                             const SynthOptions& options)
    : impl_(std::make_unique<Impl>()) {
  options.Check();
  impl_->options = options;
  impl_->camera = truth.camera;
  impl_->poses = truth.poses;
  impl_->marker_map = SynthMarkerMap(options);
  impl_->clutter = ParseClutter(options.clutter);
  impl_->blur_pad = std::ceil(4 * std::max(0.0, options.blur_sigma_px));
  impl_->BuildGain();
  impl_->BuildBackground();
  impl_->BuildNoise();
}

SynthRenderer::~SynthRenderer() = default;

cv::Mat SynthRenderer::Render(int frame) const { return impl_->Render(frame); }

cv::Mat RenderFrame(const SynthTruth& truth, int frame,
                    const SynthOptions& options) {
  SynthRenderer renderer(truth, options);
  return renderer.Render(frame);
}

}  // namespace coplanar
