#include "riccati_kernels.hpp"

namespace springbok::solver {

// The products with the stage blocks. w = (x_k, u_k, p): with no parameters a
// contiguous segment of d, otherwise gathered into w_ (coefficient loops: Eigen's
// segment assignments cost as much as the products at these sizes).
template <int Shape>
void RiccatiKkt::gather_w(int k, ConstVec d) const {
  constexpr int NW = Sizes<Shape>::nw, NP = Sizes<Shape>::np;
  const int np = NP >= 0 ? NP : layout_.num_parameters, nw = NW >= 0 ? NW : layout_.stages[k].nx + layout_.stages[k].nu + np;
  const int nxu = nw - np, x0 = layout_.stages[k].x_offset, p0 = layout_.p_offset;
  for (int i = 0; i < nxu; ++i) w_[i] = d[x0 + i];
  for (int i = 0; i < np; ++i) w_[nxu + i] = d[p0 + i];
}

// out_w += hw: the stage's part of a product back into the flat vector.
template <int Shape>
void RiccatiKkt::scatter_add_hw(int k, Vec out) const {
  constexpr int NW = Sizes<Shape>::nw, NP = Sizes<Shape>::np;
  const int np = NP >= 0 ? NP : layout_.num_parameters, nw = NW >= 0 ? NW : layout_.stages[k].nx + layout_.stages[k].nu + np;
  const int nxu = nw - np, x0 = layout_.stages[k].x_offset, p0 = layout_.p_offset;
  for (int i = 0; i < nxu; ++i) out[x0 + i] += hw_[i];
  for (int i = 0; i < np; ++i) out[p0 + i] += hw_[nxu + i];
}

template <int Shape>
void RiccatiKkt::hessian_stage(int k, ConstVec d, Vec out) const {
  constexpr int NW = Sizes<Shape>::nw, NP = Sizes<Shape>::np;
  const int np = NP >= 0 ? NP : layout_.num_parameters;
  const auto& s = layout_.stages[k];
  const int nw = NW >= 0 ? NW : s.nx + s.nu + np;
  if (np == 0) {
    small_product<false, NW, NW, 1>(data_[k].hessian, d.segment(s.x_offset, nw), out.segment(s.x_offset, nw), 1.0, true);
    return;
  }
  gather_w<Shape>(k, d);
  small_product<false, NW, NW, 1>(data_[k].hessian, w_.head(nw), hw_.head(nw), 1.0, false);
  scatter_add_hw<Shape>(k, out);
}

template <int Shape>
void RiccatiKkt::jacobian_stage(int k, ConstVec d, Vec out) const {
  constexpr int NW = Sizes<Shape>::nw, NP = Sizes<Shape>::np, NX1 = Sizes<Shape>::nx1;
  const int np = NP >= 0 ? NP : layout_.num_parameters;
  const auto& s = layout_.stages[k];
  const int nw = NW >= 0 ? NW : s.nx + s.nu + np;
  if (np > 0) gather_w<Shape>(k, d);
  const ConstVec w = np > 0 ? ConstVec(w_.head(nw)) : ConstVec(d.segment(s.x_offset, nw));
  small_product<false, -1, NW, 1>(data_[k].path_jacobian, w, out.segment(s.g_offset, s.ng), 1.0, false);
  if (s.nx_next > 0) {
    const int nx1 = NX1 >= 0 ? NX1 : s.nx_next, next_x = layout_.stages[k + 1].x_offset;
    for (int i = 0; i < nx1; ++i) out[s.d_offset + i] = d[next_x + i];
    small_product<false, NX1, NW, 1>(data_[k].dynamics_jacobian, w, out.segment(s.d_offset, nx1), -1.0, true);
  }
}

template <int Shape>
void RiccatiKkt::jacobian_transpose_stage(int k, ConstVec v, Vec out) const {
  constexpr int NW = Sizes<Shape>::nw, NP = Sizes<Shape>::np, NX1 = Sizes<Shape>::nx1;
  const int np = NP >= 0 ? NP : layout_.num_parameters;
  const auto& s = layout_.stages[k];
  const int nw = NW >= 0 ? NW : s.nx + s.nu + np;
  small_product<true, NW, -1, 1>(data_[k].path_jacobian, v.segment(s.g_offset, s.ng), hw_.head(nw), 1.0, false);
  if (s.nx_next > 0) {
    const int nx1 = NX1 >= 0 ? NX1 : s.nx_next, next_x = layout_.stages[k + 1].x_offset;
    small_product<true, NW, NX1, 1>(data_[k].dynamics_jacobian, v.segment(s.d_offset, nx1), hw_.head(nw), -1.0, true);
    for (int i = 0; i < nx1; ++i) out[next_x + i] += v[s.d_offset + i];
  }
  scatter_add_hw<Shape>(k, out);
}

void RiccatiKkt::hessian_times(ConstVec d, Vec out) const {
  out = delta_ * d;
  for (int k = 0; k < static_cast<int>(layout_.stages.size()); ++k)
    with_shape(work_[k].shape, [&](auto shape) { hessian_stage<decltype(shape)::value>(k, d, out); });
}

void RiccatiKkt::jacobian_times(ConstVec d, Vec out) const {
  for (int k = 0; k < static_cast<int>(layout_.stages.size()); ++k)
    with_shape(work_[k].shape, [&](auto shape) { jacobian_stage<decltype(shape)::value>(k, d, out); });
}

void RiccatiKkt::jacobian_transpose_times(ConstVec v, Vec out) const {
  out.setZero();
  for (int k = 0; k < static_cast<int>(layout_.stages.size()); ++k)
    with_shape(work_[k].shape, [&](auto shape) { jacobian_transpose_stage<decltype(shape)::value>(k, v, out); });
}

}  // namespace springbok::solver
