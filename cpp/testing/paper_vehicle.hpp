#pragma once
// Models whose boxes the paper's discs cover (ρ1 = 3.6 m about the tractor's rear axle, ρ2 = 2.0 m
// about the trailer's): a 2 m wide tractor reaching 3.4 m ahead of its axle and 1 m behind (corners
// 3.54 m away), and a 2 m wide trailer cart 1.7 m ahead and 1 m behind its axle (corners 1.97 m away;
// its drawbar reaches the hitch l2 = 5.5 m ahead). The tests that check the paper's barriers exactly
// (paper_config, ecbf_config) use them: the filter refuses those configurations for the default boxes.

#include "mcbf/model/msttr.hpp"
#include "mcbf/model/ssttr.hpp"

namespace mcbf::test {

inline Footprint paper_tractor_box() { return Footprint{3.4, 1.0, 2.0}; }
inline Footprint paper_trailer_box() { return Footprint{1.7, 1.0, 2.0}; }

inline Msttr paper_msttr() {
  MsttrParams p;
  p.tractor = paper_tractor_box();
  p.trailer = paper_trailer_box();
  return Msttr(p);
}

inline Ssttr paper_ssttr() {
  SsttrParams p;
  p.tractor = paper_tractor_box();
  p.trailer = paper_trailer_box();
  return Ssttr(p);
}

}  // namespace mcbf::test
