// NumPy indexing on static shapes: integers, slices, ellipsis, newaxis, integer arrays and constant boolean
// masks, placed as NumPy places them; keypoint indices checked against K.
#include <algorithm>

#include "lang/compiler_interp.hpp"

namespace rekep::lang::compiler::detail {

std::vector<IndexItem> Interp::index_items(const Expr& ix) {
  std::vector<IndexItem> items;
  auto one = [&](const Expr& e) {
    loc = {e.line, e.column};
    IndexItem it;
    it.at = loc;
    if (e.kind == Ex::Slice) {
      it.k = IndexItem::Slice;
      auto bound = [&](const Expr& x) -> std::optional<std::int64_t> {
        if (x.kind == Ex::None) return std::nullopt;
        Value v = eval(x);
        if (v.k == VK::None) return std::nullopt;
        return const_int(v, "a slice bound");
      };
      it.start = bound(e.kids[0]);
      it.stop = bound(e.kids[1]);
      it.step = bound(e.kids[2]);
      items.push_back(std::move(it));
      return;
    }
    add_index_value(eval(e), items, it.at);
  };
  if (ix.kind == Ex::Tuple)
    for (const Expr& e : ix.kids) one(e);
  else
    one(ix);
  return items;
}
void Interp::add_index_value(const Value& v, std::vector<IndexItem>& items, Loc at) {
  IndexItem it;
  it.at = at;
  if (v.k == VK::Ellipsis) {
    it.k = IndexItem::Ellipsis;
  } else if (v.k == VK::None) {
    it.k = IndexItem::NewAxis;
  } else if (v.k == VK::Tuple) {
    for (const Value& x : v.items) add_index_value(x, items, at);
    return;
  } else {
    const Value a = numeric(v);
    if (a.dt == DT::Float)
      fail(loc, "only integers, slices (`:`), ellipsis (`...`), None and integer arrays are valid indices");
    if (!all_const(a)) fail(loc, "an index must be a constant, not a value computed from the inputs");
    if (a.dt == DT::Bool && !a.shape.empty()) {  // boolean mask -> the indices of its true elements
      if (a.shape.size() != 1) fail(loc, "boolean masks of more than one dimension are not supported");
      it.k = IndexItem::Array;
      for (std::size_t i = 0; i < a.size(); ++i)
        if (g_.val(a.el[i]) != 0) it.vals.push_back(static_cast<std::int64_t>(i));
      it.shape = {static_cast<int>(it.vals.size())};
      it.i = -1;  // marks a mask (its length is checked against the axis)
      it.start = static_cast<std::int64_t>(a.size());
    } else if (a.shape.empty()) {
      it.k = IndexItem::Int;
      it.i = static_cast<std::int64_t>(g_.val(a.el[0]));
    } else {
      it.k = IndexItem::Array;
      it.shape = a.shape;
      for (int e : a.el) it.vals.push_back(static_cast<std::int64_t>(g_.val(e)));
    }
  }
  items.push_back(std::move(it));
}

std::int64_t Interp::normalize(std::int64_t i, int dim, std::size_t axis, bool kp) {
  if (i < -dim || i >= dim) {
    if (kp && axis == 0) fail(loc, "keypoint index " + std::to_string(i) + " is out of range: " + keypoint_range(dim));
    fail(loc, "index " + std::to_string(i) + " is out of bounds for axis " + std::to_string(axis) + " with size " +
                  std::to_string(dim));
  }
  return i < 0 ? i + dim : i;
}

// A slice of the keypoint axis (`dim` keypoints) must name existing rows and select at least one (NumPy would
// clip its bounds and give an empty array, whose mean is NaN).
void Interp::check_keypoint_slice(const IndexItem& it, int dim, int len) {
  auto bound = [](const std::optional<std::int64_t>& b) { return b ? std::to_string(*b) : std::string(); };
  std::string text = "slice keypoints[";  // appended piecewise: GCC 12's -Wrestrict misfires on "..." + string&&
  text += bound(it.start);
  text += ":";
  text += bound(it.stop);
  if (it.step) (text += ":") += bound(it.step);
  text += "]";
  const std::string range = keypoint_range(dim);
  for (const auto& b : {it.start, it.stop})
    if (b && (*b < -dim || *b > dim)) fail(loc, text + " is out of range: " + range);
  if (len == 0) fail(loc, text + " selects no keypoints: " + range);
}

std::pair<std::vector<int>, std::vector<std::size_t>> Interp::index_positions(const std::vector<int>& shape,
                                                                              std::vector<IndexItem> items, bool kp,
                                                                              bool* basic) {
  int consumed = 0, ellipses = 0;
  for (const IndexItem& it : items) {
    if (it.k == IndexItem::Ellipsis)
      ++ellipses;
    else if (it.k != IndexItem::NewAxis)
      ++consumed;
  }
  if (ellipses > 1) fail(loc, "an index can only have a single ellipsis ('...')");
  if (consumed > static_cast<int>(shape.size()))
    fail(loc, "too many indices for array: array is " + std::to_string(shape.size()) + "-dimensional, but " +
                  std::to_string(consumed) + " were indexed");
  {  // expand the ellipsis / pad with full slices
    std::vector<IndexItem> full;
    IndexItem all;
    all.k = IndexItem::Slice;
    for (IndexItem& it : items) {
      if (it.k == IndexItem::Ellipsis) {
        for (int i = 0; i < static_cast<int>(shape.size()) - consumed; ++i) full.push_back(all);
        consumed = static_cast<int>(shape.size());
      } else {
        full.push_back(std::move(it));
      }
    }
    for (int i = consumed; i < static_cast<int>(shape.size()); ++i) full.push_back(all);
    items = std::move(full);
  }
  bool any_array = false;
  for (const IndexItem& it : items) any_array |= it.k == IndexItem::Array;
  *basic = !any_array;
  // per item: source axis (or -1), and for slices their (start, step, len)
  struct Axis {
    int src = -1;
    bool adv = false;
    std::int64_t start = 0, step = 1;
    int len = 1;
  };
  std::vector<Axis> ax(items.size());
  std::vector<std::vector<int>> adv_shapes;
  int src = 0;
  for (std::size_t k = 0; k < items.size(); ++k) {
    IndexItem& it = items[k];
    loc = it.at;
    if (it.k == IndexItem::NewAxis) continue;
    ax[k].src = src;
    const int dim = shape[static_cast<std::size_t>(src)];
    if (it.k == IndexItem::Slice) {
      const std::int64_t step = it.step.value_or(1);
      if (step == 0) fail(loc, "slice step cannot be zero");
      const std::int64_t lower = step > 0 ? 0 : -1, upper = step > 0 ? dim : dim - 1;
      auto clampb = [&](std::optional<std::int64_t> v, std::int64_t dflt) {
        if (!v) return dflt;
        std::int64_t x = *v;
        if (x < 0)
          x = std::max(x + dim, lower);
        else
          x = std::min(x, upper);
        return x;
      };
      const std::int64_t start = clampb(it.start, step > 0 ? lower : upper);
      const std::int64_t stop = clampb(it.stop, step > 0 ? upper : lower);
      std::int64_t len = step > 0 ? (stop - start + step - 1) / step : (start - stop - step - 1) / (-step);
      ax[k].start = start;
      ax[k].step = step;
      ax[k].len = static_cast<int>(std::max<std::int64_t>(0, len));
      if (kp && src == 0) check_keypoint_slice(it, dim, ax[k].len);
    } else if (it.k == IndexItem::Int) {
      it.i = normalize(it.i, dim, static_cast<std::size_t>(src), kp);
      if (any_array) {
        ax[k].adv = true;
        it.k = IndexItem::Array;
        it.vals = {it.i};
        it.shape = {};
        adv_shapes.push_back({});
      }
    } else {  // Array
      if (it.i == -1 && it.start && *it.start != dim)
        fail(loc, "boolean index did not match indexed array along axis " + std::to_string(src) + "; size of axis is " +
                      std::to_string(dim) + " but size of boolean index is " + std::to_string(*it.start));
      for (std::int64_t& v : it.vals) v = normalize(v, dim, static_cast<std::size_t>(src), kp);
      if (kp && src == 0 && it.vals.empty()) fail(loc, "this index selects no keypoints: " + keypoint_range(dim));
      ax[k].adv = true;
      adv_shapes.push_back(it.shape);
    }
    ++src;
  }
  std::vector<int> bshape;
  for (const auto& s : adv_shapes) bshape = broadcast_shape(bshape, s);
  // advanced indices adjacent -> their dims replace them in place, otherwise they go first
  int first_adv = -1, last_adv = -1;
  for (std::size_t k = 0; k < items.size(); ++k)
    if (ax[k].adv) {
      if (first_adv < 0) first_adv = static_cast<int>(k);
      last_adv = static_cast<int>(k);
    }
  bool adjacent = true;
  for (int k = first_adv; k >= 0 && k <= last_adv; ++k) adjacent &= ax[static_cast<std::size_t>(k)].adv;
  // output axes: list of (item k, or -2 for the advanced block)
  std::vector<int> out_axes;
  std::vector<int> out_shape;
  auto put_adv = [&] {
    out_axes.push_back(-2);
    out_shape.insert(out_shape.end(), bshape.begin(), bshape.end());
  };
  if (first_adv >= 0 && !adjacent) put_adv();
  for (std::size_t k = 0; k < items.size(); ++k) {
    if (ax[k].adv) {
      if (adjacent && static_cast<int>(k) == first_adv) put_adv();
      continue;
    }
    if (items[k].k == IndexItem::Int) continue;
    out_axes.push_back(static_cast<int>(k));
    out_shape.push_back(items[k].k == IndexItem::NewAxis ? 1 : ax[k].len);
  }
  const std::size_t n = numel(out_shape);
  check_size(n);
  std::vector<std::size_t> src_strides(shape.size());
  {
    std::size_t st = 1;
    for (std::size_t d = shape.size(); d-- > 0;) {
      src_strides[d] = st;
      st *= static_cast<std::size_t>(shape[d]);
    }
  }
  std::vector<std::vector<std::size_t>> adv_idx(items.size());
  for (std::size_t k = 0; k < items.size(); ++k)
    if (ax[k].adv) adv_idx[k] = broadcast_index(items[k].shape, bshape);
  std::vector<std::size_t> pos(n);
  std::vector<int> m(out_shape.size(), 0);
  for (std::size_t f = 0; f < n; ++f) {
    // decode: walk out_axes, consuming out dims
    std::size_t d = 0, adv_flat = 0;
    std::vector<std::int64_t> item_pos(items.size(), 0);
    for (int oa : out_axes) {
      if (oa == -2) {
        std::size_t fl = 0;
        for (std::size_t j = 0; j < bshape.size(); ++j)
          fl = fl * static_cast<std::size_t>(bshape[j]) + static_cast<std::size_t>(m[d + j]);
        adv_flat = fl;
        d += bshape.size();
      } else {
        item_pos[static_cast<std::size_t>(oa)] = m[d++];
      }
    }
    std::size_t p = 0;
    for (std::size_t k = 0; k < items.size(); ++k) {
      if (ax[k].src < 0) continue;
      std::int64_t s;
      if (ax[k].adv)
        s = items[k].vals[adv_idx[k][adv_flat]];
      else if (items[k].k == IndexItem::Int)
        s = items[k].i;
      else
        s = ax[k].start + ax[k].step * item_pos[k];
      p += src_strides[static_cast<std::size_t>(ax[k].src)] * static_cast<std::size_t>(s);
    }
    pos[f] = p;
    for (std::size_t j = out_shape.size(); j-- > 0;) {
      if (++m[j] < out_shape[j]) break;
      m[j] = 0;
    }
  }
  return {out_shape, pos};
}

Value Interp::subscript(const Value& base, const Expr& ix) {
  if (base.k == VK::List || base.k == VK::Tuple) {
    std::vector<IndexItem> items = index_items(ix);
    if (items.size() != 1) fail(loc, std::string(kind_name(base)) + " indices must be a single integer or slice");
    const int n = static_cast<int>(base.items.size());
    IndexItem& it = items[0];
    if (it.k == IndexItem::Int) return base.items[static_cast<std::size_t>(normalize(it.i, n, 0, false))];
    if (it.k != IndexItem::Slice) fail(loc, std::string(kind_name(base)) + " indices must be integers or slices");
    bool basic;
    auto [shape, pos] = index_positions({n}, {it}, false, &basic);
    Value r = base;
    r.items.clear();
    for (std::size_t p : pos) r.items.push_back(base.items[p]);
    return r;
  }
  if (base.k != VK::Arr) fail(loc, std::string("'") + kind_name(base) + "' object is not subscriptable");
  if (base.shape.empty()) fail(loc, "invalid index to a scalar");
  bool basic;
  auto [shape, pos] = index_positions(base.shape, index_items(ix), base.name == "keypoints", &basic);
  Value r = arr(shape, {}, base.dt);
  for (std::size_t p : pos) r.el.push_back(base.el[p]);
  r.view = basic && !shape.empty();
  return r;
}

}  // namespace rekep::lang::compiler::detail
