#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <numbers>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <vantage/base/options.hpp>
#include <vantage/planner/skeleton.hpp>

#include "check.hpp"
#include "grid_ops.hpp"

namespace vantage::planner {
namespace {

// Neighbourhood code of a pixel: bit k is set when neighbour P(k + 2) of Zhang and Suen is
// foreground, P2 = (row - 1, col), then clockwise: P3 NE, P4 E, P5 SE, P6 S, P7 SW, P8 W, P9 NW
// (row - 1 is "up" in image terms, the lower y in grid terms; the algorithm does not care).
int neighbourhood(const std::uint8_t* img, std::int64_t i, std::int64_t w) {
  return (img[i - w] != 0) | (img[i - w + 1] != 0) << 1 | (img[i + 1] != 0) << 2 |
         (img[i + w + 1] != 0) << 3 | (img[i + w] != 0) << 4 | (img[i + w - 1] != 0) << 5 |
         (img[i - 1] != 0) << 6 | (img[i - w - 1] != 0) << 7;
}

constexpr std::array<std::array<bool, 256>, 2> make_zhang_suen_table() {
  std::array<std::array<bool, 256>, 2> table{};
  for (int code = 0; code < 256; ++code) {
    int p[8] = {};
    int b = 0;
    for (int k = 0; k < 8; ++k) {
      p[k] = (code >> k) & 1;
      b += p[k];
    }
    int a = 0;
    for (int k = 0; k < 8; ++k) a += (p[k] == 0 && p[(k + 1) % 8] == 1) ? 1 : 0;
    // p[0] = P2 (N), p[2] = P4 (E), p[4] = P6 (S), p[6] = P8 (W).
    const bool first = p[0] * p[2] * p[4] == 0 && p[2] * p[4] * p[6] == 0;
    const bool second = p[0] * p[2] * p[6] == 0 && p[0] * p[4] * p[6] == 0;
    const bool common = a == 1 && b >= 2 && b <= 6;
    table[0][static_cast<std::size_t>(code)] = common && first;
    table[1][static_cast<std::size_t>(code)] = common && second;
  }
  return table;
}

constexpr auto kZhangSuen = make_zhang_suen_table();

// Yokoi's 8-connectivity number of a neighbourhood code: 1 when the pixel is simple (removing
// it changes no connectivity), given it is not an end.
constexpr int connectivity_number(int code) {
  // x1..x8 counter-clockwise from east: E, NE, N, NW, W, SW, S, SE.
  const int bit_of[8] = {2, 1, 0, 7, 6, 5, 4, 3};
  int x[9] = {};
  for (int k = 0; k < 8; ++k) x[k] = 1 - ((code >> bit_of[k]) & 1);  // complements
  x[8] = x[0];
  int n = 0;
  for (int k = 0; k < 8; k += 2) n += x[k] - x[k] * x[k + 1] * x[(k + 2) % 8];
  return n;
}

constexpr std::array<bool, 256> make_staircase_table() {
  std::array<bool, 256> table{};
  for (int code = 0; code < 256; ++code) {
    const bool n = code & 1, e = code & 4, s = code & 16, w = code & 64;
    int degree = 0;
    for (int k = 0; k < 8; ++k) degree += (code >> k) & 1;
    const bool corner = (n && e) || (e && s) || (s && w) || (w && n);
    table[static_cast<std::size_t>(code)] = degree >= 2 && corner && connectivity_number(code) == 1;
  }
  return table;
}

constexpr auto kStaircase = make_staircase_table();

int degree_of(int code) {
  return std::popcount(static_cast<unsigned>(code));
}

bool on_border(std::int64_t i, int width, int height) {
  const std::int64_t x = i % width, y = i / width;
  return x == 0 || y == 0 || x == width - 1 || y == height - 1;
}

// Reads the neighbourhood of pixels that may lie on the border (outside counts as background).
int neighbourhood_checked(const std::uint8_t* img, std::int64_t i, int width, int height) {
  if (!on_border(i, width, height)) return neighbourhood(img, i, width);
  const std::int64_t x = i % width, y = i / width;
  static constexpr int kDx[8] = {0, 1, 1, 1, 0, -1, -1, -1};
  static constexpr int kDy[8] = {-1, -1, 0, 1, 1, 1, 0, -1};
  int code = 0;
  for (int k = 0; k < 8; ++k) {
    const std::int64_t nx = x + kDx[k], ny = y + kDy[k];
    if (nx >= 0 && ny >= 0 && nx < width && ny < height && img[ny * width + nx] != 0) {
      code |= 1 << k;
    }
  }
  return code;
}

void reduce_staircases(std::span<std::uint8_t> mask, int width, int height) {
  std::uint8_t* img = mask.data();
  for (std::int64_t i = 0; i < static_cast<std::int64_t>(mask.size()); ++i) {
    if (img[i] != 0 &&
        kStaircase[static_cast<std::size_t>(neighbourhood_checked(img, i, width, height))]) {
      img[i] = 0;
    }
  }
}

}  // namespace

const options::Schema<SkeletonOptions>& SkeletonOptions::schema() {
  static const options::Schema<SkeletonOptions> s = [] {
    options::Schema<SkeletonOptions> o;
    o.add("free_threshold", &SkeletonOptions::free_threshold, {0, 100}, "%",
          "Map values 0..this are free")
        .add("clearance", &SkeletonOptions::clearance, {0.0, 10.0}, "m",
             "Free cells nearer than this to non-free cells are dropped")
        .add("min_branch_length", &SkeletonOptions::min_branch_length, {0.0, 100.0}, "m",
             "Shorter skeleton spurs are pruned")
        .add("max_attach_distance", &SkeletonOptions::max_attach_distance, {0.0, 100.0}, "m",
             "Distance the robot may be from the cleared free region");
    return o;
  }();
  return s;
}

PlannerResult<void> SkeletonOptions::validate() const {
  if (auto e = schema().check_fields(*this)) {
    return fail(PlannerError::kInvalidOptions, "skeleton.{}", *e);
  }
  return {};
}

void thin_zhang_suen(std::span<std::uint8_t> image, int width, int height) {
  detail::check(
      width >= 0 && height >= 0 &&
          image.size() == static_cast<std::size_t>(width) * static_cast<std::size_t>(height),
      "thin_zhang_suen: image size matches width x height");
  std::uint8_t* img = image.data();
  for (std::uint8_t& v : image) v = v != 0 ? 1 : 0;
  if (width < 3 || height < 3) return;
  const std::int64_t w = width;
  const std::int64_t offsets[8] = {-w, -w + 1, 1, w + 1, w, w - 1, -1, -w - 1};

  // dirty[t]: pixels whose neighbourhood changed since sub-iteration t last examined them.
  std::vector<std::int32_t> dirty[2];
  std::vector<std::uint8_t> queued(image.size(), 0);
  for (std::int64_t y = 1; y + 1 < height; ++y) {
    for (std::int64_t x = 1; x + 1 < width; ++x) {
      const std::int64_t i = y * w + x;
      if (img[i] == 0 || neighbourhood(img, i, w) == 0xFF) continue;
      dirty[0].push_back(static_cast<std::int32_t>(i));
      dirty[1].push_back(static_cast<std::int32_t>(i));
      queued[static_cast<std::size_t>(i)] = 3;
    }
  }
  std::vector<std::int32_t> list, removed;
  while (!dirty[0].empty() || !dirty[1].empty()) {
    for (int t = 0; t < 2; ++t) {
      list.swap(dirty[t]);
      dirty[t].clear();
      removed.clear();
      const auto bit = static_cast<std::uint8_t>(1 << t);
      for (const std::int32_t i : list) {
        queued[static_cast<std::size_t>(i)] &= static_cast<std::uint8_t>(~bit);
        if (img[i] != 0 && kZhangSuen[static_cast<std::size_t>(t)]
                                     [static_cast<std::size_t>(neighbourhood(img, i, w))]) {
          removed.push_back(i);
        }
      }
      for (const std::int32_t i : removed) img[i] = 0;
      for (const std::int32_t i : removed) {
        for (const std::int64_t d : offsets) {
          const std::int64_t j = i + d;
          if (img[j] == 0 || on_border(j, width, height)) continue;
          std::uint8_t& q = queued[static_cast<std::size_t>(j)];
          for (int u = 0; u < 2; ++u) {
            if ((q & (1 << u)) == 0) {
              q = static_cast<std::uint8_t>(q | (1 << u));
              dirty[u].push_back(static_cast<std::int32_t>(j));
            }
          }
        }
      }
    }
  }
}

void prune_spurs(std::span<std::uint8_t> mask, int width, int height, double resolution,
                 double min_length, std::span<const float> clearance) {
  detail::check(mask.size() == static_cast<std::size_t>(width) * static_cast<std::size_t>(height),
                "prune_spurs: mask size matches width x height");
  detail::check(clearance.empty() || clearance.size() == mask.size(),
                "prune_spurs: one clearance per pixel");
  const auto radius = [&](std::int64_t i) {
    return clearance.empty() ? 0.0 : static_cast<double>(clearance[static_cast<std::size_t>(i)]);
  };
  for (std::uint8_t& v : mask) v = v != 0 ? 1 : 0;
  reduce_staircases(mask, width, height);
  if (min_length <= 0.0) return;
  std::uint8_t* img = mask.data();
  static constexpr int kDx[8] = {0, 1, 1, 1, 0, -1, -1, -1};
  static constexpr int kDy[8] = {-1, -1, 0, 1, 1, 1, 0, -1};
  const auto neighbours = [&](std::int64_t i, std::int64_t out[8]) {
    const std::int64_t x = i % width, y = i / width;
    int n = 0;
    for (int k = 0; k < 8; ++k) {
      const std::int64_t nx = x + kDx[k], ny = y + kDy[k];
      if (nx >= 0 && ny >= 0 && nx < width && ny < height && img[ny * width + nx] != 0) {
        out[n++] = ny * width + nx;
      }
    }
    return n;
  };
  std::vector<std::int64_t> branch;
  for (int pass = 0; pass < 64; ++pass) {
    std::vector<std::int64_t> ends;
    for (std::int64_t i = 0; i < static_cast<std::int64_t>(mask.size()); ++i) {
      if (img[i] != 0 && degree_of(neighbourhood_checked(img, i, width, height)) == 1) {
        ends.push_back(i);
      }
    }
    bool removed_any = false;
    for (const std::int64_t end : ends) {
      std::int64_t nb[8];
      if (img[end] == 0 || neighbours(end, nb) != 1) continue;
      branch.assign(1, end);
      double length = 0.0;
      std::int64_t prev = -1, cur = end;
      bool prune = false;
      while (length - radius(cur) < min_length && branch.size() <= mask.size()) {
        const int n = neighbours(cur, nb);
        if (cur != end && n >= 3) {  // reached a junction: the branch ends before it
          branch.pop_back();
          prune = length - radius(cur) < min_length;
          break;
        }
        if (cur != end && n == 1) break;  // the other end of a free-standing path
        std::int64_t next = -1;
        for (int k = 0; k < n; ++k) {
          if (nb[k] != prev) {
            next = nb[k];
            break;
          }
        }
        if (next < 0) break;
        const bool diagonal = (next % width != cur % width) && (next / width != cur / width);
        length += diagonal ? std::numbers::sqrt2 * resolution : resolution;
        prev = cur;
        cur = next;
        branch.push_back(cur);
      }
      if (!prune) continue;
      for (const std::int64_t i : branch) img[i] = 0;
      removed_any = removed_any || !branch.empty();
    }
    if (!removed_any) break;
    reduce_staircases(mask, width, height);
  }
}

PlannerResult<SkeletonBuilder> SkeletonBuilder::create(const SkeletonOptions& options) {
  if (auto ok = options.validate(); !ok) return std::unexpected(ok.error());
  return SkeletonBuilder(options);
}

Skeleton SkeletonBuilder::build(const grid::OccupancyGrid& map,
                                const Eigen::Vector2d& robot) const {
  const grid::GridGeometry& g = map.geometry;
  Skeleton out;
  out.geometry = g;
  if (g.width <= 0 || g.height <= 0) return out;

  // Padded by one cell of "not free" so that nothing touches the image border.
  const int pw = g.width + 2, ph = g.height + 2;
  cv::Mat free_mask(ph, pw, CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < g.height; ++y) {
    const std::int8_t* row = map.cells.data() + static_cast<std::size_t>(y) * g.width;
    auto* dst = free_mask.ptr<std::uint8_t>(y + 1) + 1;
    for (int x = 0; x < g.width; ++x) {
      dst[x] = (row[x] >= 0 && row[x] <= options_.free_threshold) ? 255 : 0;
    }
  }
  cv::Mat cleared;
  const int radius = static_cast<int>(std::lround(options_.clearance / g.resolution));
  if (radius > 0) {
    const cv::Mat disc =
        cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * radius + 1, 2 * radius + 1));
    cv::erode(free_mask, cleared, disc, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  } else {
    cleared = free_mask;
  }

  const auto attach = detail::nearest_where(free_mask, cleared, g.cell_at(robot),
                                            options_.max_attach_distance / g.resolution);
  if (!attach) return out;
  out.start = *attach;

  std::vector<std::uint8_t> region = detail::flood_fill_8(cleared, {attach->x + 1, attach->y + 1});
  std::vector<std::uint8_t> skeleton = region;
  thin_zhang_suen(skeleton, pw, ph);
  std::vector<float> clearance;
  if (options_.min_branch_length > 0.0) {
    const cv::Mat region_image(ph, pw, CV_8UC1, region.data());
    cv::Mat distance;
    cv::distanceTransform(region_image, distance, cv::DIST_L2, cv::DIST_MASK_3, CV_32F);
    clearance.assign(distance.ptr<float>(0), distance.ptr<float>(0) + region.size());
    for (float& d : clearance) d *= static_cast<float>(g.resolution);
  }
  prune_spurs(skeleton, pw, ph, g.resolution, options_.min_branch_length, clearance);

  out.region.assign(g.cell_count(), 0);
  out.mask.assign(g.cell_count(), 0);
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      const std::size_t src =
          static_cast<std::size_t>(y + 1) * pw + static_cast<std::size_t>(x + 1);
      const std::size_t dst = g.linear({x, y});
      out.region[dst] = region[src];
      if (skeleton[src] != 0) {
        out.mask[dst] = 1;
        out.cells.push_back({x, y});
      }
    }
  }
  return out;
}

}  // namespace vantage::planner
