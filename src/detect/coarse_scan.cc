// The coarse colour scan: every step-th pixel through the look-up table,
// runs of set samples per row joined into components (see detector.h).
#include <algorithm>
#include <array>
#include <cstdlib>
#include <vector>

#include "detector_impl.h"

namespace coplanar {
namespace {

using detection::LutIndex;

// A horizontal run of set samples in one coarse row, with union-find.
struct Run {
  int row, x0, x1;  // samples x0..x1 inclusive
  int parent;
};

int FindRoot(std::vector<Run>& runs, int i) {
  while (runs[i].parent != i) {
    runs[i].parent = runs[runs[i].parent].parent;
    i = runs[i].parent;
  }
  return i;
}

}  // namespace

const MarkerDetector::Impl::ChromaTable& MarkerDetector::Impl::ChromaTableFor(
    const FramePixels& pixels) const {
  std::lock_guard<std::mutex> lock(chroma_mutex);
  ChromaTable& table = chroma_tables[pixels.colour_key()];
  if (table.bits.empty()) {
    table.bits.assign(size_t{1} << 16, 0);
    table.grey_reach.fill(128);
    pixels.ForEachColour(
        [&](int u, int v, const std::uint8_t* bgr, const std::uint8_t* luma) {
          const int reach = std::max(std::abs(u - 128), std::abs(v - 128));
          std::uint8_t bits = 0;
          for (int k = 0; k < 256; ++k, bgr += 3) {
            const std::uint8_t b = lut[LutIndex(bgr[0], bgr[1], bgr[2])];
            bits |= b;
            std::uint8_t& r = table.grey_reach[luma[k] >> 4];
            if (b && reach < r) r = static_cast<std::uint8_t>(reach);
          }
          table.bits[(u << 8) | v] = bits;
        });
  }
  return table;
}

namespace {

// Whether the n samples (luma y[2 k], chroma u[k], v[k]) all lie nearer
// grey than their luma's reach, in both u and v (branch-free).
bool NearGrey(const std::uint8_t* y, const std::uint8_t* u,
              const std::uint8_t* v, int n,
              const std::array<std::uint8_t, 16>& reach) {
  int far = 0;
  for (int k = 0; k < n; ++k) {
    const int r = reach[y[2 * k] >> 4];
    far |= (std::abs(u[k] - 128) >= r) | (std::abs(v[k] - 128) >= r);
  }
  return far == 0;
}

// Appends row j's runs of `bit` in row_bits (cols samples) to `r`, joined
// (8-connectivity) with the previous row's runs r[prev_begin, prev_end).
void AddRowRuns(const std::uint8_t* row_bits, int cols, int j, std::uint8_t bit,
                int prev_begin, int prev_end, std::vector<Run>& r) {
  for (int i = 0; i < cols;) {
    if (!(row_bits[i] & bit)) {
      ++i;
      continue;
    }
    int k = i;
    while (k + 1 < cols && (row_bits[k + 1] & bit)) ++k;
    const int index = static_cast<int>(r.size());
    r.push_back({j, i, k, index});
    // Union with the runs of the previous row that touch it.
    for (int q = prev_begin; q < prev_end; ++q) {
      if (r[q].x1 < i - 1) continue;
      if (r[q].x0 > k + 1) break;
      const int a = FindRoot(r, q), c = FindRoot(r, index);
      if (a != c) r[std::max(a, c)].parent = std::min(a, c);
    }
    i = k + 1;
  }
}

// A component's bounding box in coarse samples, and its sample count.
struct Box {
  int x0, y0, x1, y1;
  long count;
};

// The components of the runs `r`, by their union-find roots.
std::vector<Box> ComponentBoxes(std::vector<Run>& r) {
  std::vector<int> box_of(r.size(), -1);
  std::vector<Box> boxes;
  for (size_t i = 0; i < r.size(); ++i) {
    const int root = FindRoot(r, static_cast<int>(i));
    if (box_of[root] < 0) {
      box_of[root] = static_cast<int>(boxes.size());
      boxes.push_back({r[i].x0, r[i].row, r[i].x1, r[i].row, 0});
    }
    Box& b = boxes[box_of[root]];
    b.x0 = std::min(b.x0, r[i].x0);
    b.x1 = std::max(b.x1, r[i].x1);
    b.y0 = std::min(b.y0, r[i].row);
    b.y1 = std::max(b.y1, r[i].row);
    b.count += r[i].x1 - r[i].x0 + 1;
  }
  return boxes;
}

}  // namespace

void MarkerDetector::Impl::CoarseScan(FramePixels* pixels, const cv::Rect& rect,
                                      unsigned leg_bits, double prior_radius,
                                      const FitZone& fit_whole,
                                      std::vector<Detection>* out,
                                      DetectStats* stats) const {
  const int cols = (rect.width + step - 1) / step;
  const int rows = (rect.height + step - 1) / step;
  if (cols <= 0 || rows <= 0) return;
  // From the decoder's planes where the frame has them: the chroma table
  // first, the BGR table only for samples it passes (converted then).
  FramePixels::Yuv420 yuv;
  const bool from_yuv = pixels->Planes(&yuv);
  const ChromaTable* chroma = from_yuv ? &ChromaTableFor(*pixels) : nullptr;
  // Samples on every chroma pair (step 2 from an even column): runs of
  // kGreyRun are tested at once.
  constexpr int kGreyRun = 16;
  const bool runs_of_grey = from_yuv && step == 2 && rect.x % 2 == 0;
  const cv::Mat* bgr = from_yuv ? nullptr : &pixels->Bgr(rect);
  const int num_legs = static_cast<int>(markers.legs.size());
  // Classify the samples row by row and collect runs per leg; the marker
  // colours are rare in a frame, so labelling runs (union-find with 8-
  // connectivity to the previous row) costs far less than labelling the
  // whole grid.
  std::vector<std::vector<Run>> runs(num_legs);
  std::vector<int> prev_begin(num_legs, 0), prev_end(num_legs, 0);
  std::vector<std::uint8_t> row_bits(static_cast<size_t>(cols) + 8, 0);
  const std::uint8_t* table = lut.data();
  const int stride = 3 * step;
  for (int j = 0; j < rows; ++j) {
    const int y = rect.y + j * step;
    std::uint8_t any = 0;
    if (from_yuv) {
      const std::uint8_t* luma =
          yuv.y + static_cast<ptrdiff_t>(y) * yuv.y_stride;
      const std::uint8_t* u =
          yuv.u + static_cast<ptrdiff_t>(y / 2) * yuv.u_stride;
      const std::uint8_t* v =
          yuv.v + static_cast<ptrdiff_t>(y / 2) * yuv.v_stride;
      for (int i = 0, x = rect.x; i < cols; ++i, x += step) {
        if (runs_of_grey && i % kGreyRun == 0 && i + kGreyRun <= cols &&
            NearGrey(luma + x, u + x / 2, v + x / 2, kGreyRun,
                     chroma->grey_reach)) {
          std::fill(&row_bits[i], &row_bits[i] + kGreyRun, 0);
          i += kGreyRun - 1;
          x += (kGreyRun - 1) * step;
          continue;
        }
        std::uint8_t b = chroma->bits[(u[x / 2] << 8) | v[x / 2]] & leg_bits;
        if (b) {
          const std::uint8_t* p =
              pixels->Bgr(cv::Rect(x, y, 1, 1)).ptr<std::uint8_t>(y) + 3 * x;
          b = table[LutIndex(p[0], p[1], p[2])] & leg_bits;
        }
        row_bits[i] = b;
        any |= b;
      }
    } else {
      const std::uint8_t* src = bgr->ptr<std::uint8_t>(y) + 3 * rect.x;
      for (int i = 0; i < cols; ++i, src += stride) {
        const std::uint8_t b =
            table[LutIndex(src[0], src[1], src[2])] & leg_bits;
        row_bits[i] = b;
        any |= b;
      }
    }
    for (int l = 0; l < num_legs; ++l) {
      const int begin = static_cast<int>(runs[l].size());
      const std::uint8_t bit = static_cast<std::uint8_t>(1u << l);
      if (any & bit) {
        AddRowRuns(row_bits.data(), cols, j, bit, prev_begin[l], prev_end[l],
                   runs[l]);
      }
      prev_begin[l] = begin;
      prev_end[l] = static_cast<int>(runs[l].size());
    }
  }
  if (stats) stats->pixels_scanned += static_cast<long>(rows) * cols;
  const double sample_area = static_cast<double>(step) * step;
  const double max_extent = 2.5 * markers.max_radius_px + 2 * step;
  for (int l = 0; l < num_legs; ++l) {
    if (runs[l].empty()) continue;
    const std::vector<Box> boxes = ComponentBoxes(runs[l]);
    if (stats) stats->coarse_components += static_cast<long>(boxes.size());
    for (const Box& b : boxes) {
      const double area = b.count * sample_area;
      if (area < 0.3 * min_area || area > 2.0 * max_area) continue;
      if ((b.x1 - b.x0 + 1) * step > max_extent ||
          (b.y1 - b.y0 + 1) * step > max_extent) {
        continue;
      }
      const int x0 = rect.x + b.x0 * step - step;
      const int y0 = rect.y + b.y0 * step - step;
      const int x1 = rect.x + (b.x1 + 1) * step + step;
      const int y1 = rect.y + (b.y1 + 1) * step + step;
      Refine(pixels, l, cv::Rect(x0, y0, x1 - x0, y1 - y0), prior_radius,
             fit_whole, out, stats);
    }
  }
}

}  // namespace coplanar
