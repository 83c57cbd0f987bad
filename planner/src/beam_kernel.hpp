#pragma once
// The per-beam CSQMI kernel shared by CsqmiModel and CsqmiField.
//
// Event 0 is "no return", the others are the cells that can end the beam. w is kept divided by
// prod_{j<=l} q_j (so that nothing underflows on long unknown beams): w~_l = p_l^2 / prod_{j<=l}
// q_j and w~_0 = p_0^2 / Q. Then sum w = Q sum w~ and S2 = Q S2~, and Q cancels out of Eq. 1:
//   I = log2(sum w~) + log2(S1) - 2 log2(S2~).
// A cell with o = 0 has p = 0 and w~ = 0 and leaves reach and w~ of the later cells unchanged
// (q = 1), so it adds exact zeros to every sum and is left out of the events.

#include <cmath>
#include <cstdint>
#include <vector>

namespace vantage::planner::detail {

struct Events {
  double* p;           ///< p(e), event 0 = no return
  double* w;           ///< w~
  std::int32_t* t;     ///< range ticks, non-decreasing
  std::int32_t* cell;  ///< index along the beam of the cell of each event (event 0: -1)
};

/// Fills the events of a beam from the occupancies read(0..n_cells-1) and their range ticks and
/// returns the number of events (event 0 included). The walk stops once both the reach
/// probability and the remaining w~ mass (the sum of w~ over the rest of the beam, which equals
/// s below) are under `cutoff`: the rest then moves the sums by less than that, wherever it
/// lies. (sum_l w~_l = 1 for every beam, because o^2/q + (1-o)^2/q = 1 cell by cell.)
template <typename Read>
inline int fill_events(int n_cells, Read&& read, const std::int32_t* ticks, double cutoff,
                       const Events& ev) {
  double reach = 1.0;  // probability that the beam gets past the cells so far
  double s = 1.0;      // reach^2 / prod q
  int k = 1;
  for (int i = 0; i < n_cells; ++i) {
    const double o = read(i);
    if (o == 0.0) continue;
    const double f = 1.0 - o;
    const double inv_q = 1.0 / (o * o + f * f);
    ev.p[k] = o * reach;
    ev.w[k] = o * o * s * inv_q;
    ev.t[k] = ticks[i];
    ev.cell[k] = i;
    ++k;
    s *= f * f * inv_q;
    reach *= f;
    if (reach < cutoff && s < cutoff) break;
  }
  ev.p[0] = reach;
  ev.w[0] = s;
  ev.t[0] = 0;
  ev.cell[0] = -1;
  return k;
}

inline double combine_terms(double sum_w, double s1, double s2) {
  const double info = std::log2(sum_w) + std::log2(s1) - 2.0 * std::log2(s2);
  return info > 0.0 ? info : 0.0;
}

/// Eq. 1 over events 0..n_events-1, keeping the pairs within `window` ticks, g[k] = the
/// Gaussian at a difference of k ticks.
inline double windowed_information(const Events& ev, int n_events, const double* g,
                                   std::int32_t window) {
  const double* p = ev.p;
  const double* w = ev.w;
  const std::int32_t* t = ev.t;
  double sum_w = 0.0, s1 = 0.0, s2 = 0.0;
  for (int j = 0; j < n_events; ++j) {
    double a = 0.0, b = 0.0;
    const std::int32_t tj = t[j];
    for (int l = j + 1; l < n_events; ++l) {
      const std::int32_t d = t[l] - tj;
      if (d > window) break;
      a += g[d] * p[l];
      b += g[d] * w[l];
    }
    sum_w += w[j];
    s1 += p[j] * (p[j] + 2.0 * a);
    s2 += p[j] * (w[j] + b) + w[j] * a;
  }
  return combine_terms(sum_w, s1, s2);
}

/// Scratch for the events of beams of up to `cells` cells.
struct EventScratch {
  std::vector<double> p, w;
  std::vector<std::int32_t> t, cell;
  void reserve(std::size_t cells) {
    p.resize(cells + 1);
    w.resize(cells + 1);
    t.resize(cells + 1);
    cell.resize(cells + 1);
  }
  Events events() { return {p.data(), w.data(), t.data(), cell.data()}; }
};

}  // namespace vantage::planner::detail
