"""Models whose boxes the paper's discs cover (rho 3.6 m about the tractor's rear axle, 2.0 m about the
trailer's): a 2 m wide tractor 3.4 m ahead of its axle and 1 m behind it (corners 3.54 m away), a 2 m
wide trailer cart 1.7 m ahead of its axle and 1 m behind (corners 1.97 m away; its drawbar reaches the
hitch). The tests of the paper's own configurations (paper_safety_config, ecbf_config) use them: the
filter refuses those configurations for the default boxes, which stick out of the discs."""

from __future__ import annotations

from mcbf import _core

TRACTOR_BOX = (3.4, 1.0, 2.0)
TRAILER_BOX = (1.7, 1.0, 2.0)


def paper_sized(model_class):
    """model_class (_core.Msttr or _core.Ssttr) with the boxes above and every other parameter its default."""
    params_class = _core.MsttrParams if model_class is _core.Msttr else _core.SsttrParams
    return model_class(params_class(tractor=_core.Footprint(*TRACTOR_BOX), trailer=_core.Footprint(*TRAILER_BOX)))
