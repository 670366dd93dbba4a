#pragma once
/// @file
/// Greedy label placement in pixel space: each label, in turn, takes the
/// first candidate box around its anchor that covers no robot (or marker)
/// disc and no label placed before it, else the candidate covering least.

#include <Eigen/Core>
#include <optional>
#include <vector>

namespace mrsim::render::internal {

/// An axis-aligned box [x0, x1] x [y0, y1] in pixels (y down).
struct LabelBox {
  float x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

/// A disc labels keep clear of.
struct KeepClear {
  Eigen::Vector2f c = Eigen::Vector2f::Zero();
  float r = 0;
};

/// Area of the intersection of two boxes.
float Overlap(const LabelBox& a, const LabelBox& b);
/// 0 if the disc does not reach the box, else at least 1: the area the
/// box shares with the disc's inner square (side 1.78 r).
float Overlap(const LabelBox& a, const KeepClear& d);

/// The box of a w x h label for `anchor`, whose own radius is anchor_r
/// [px]. Candidates, in order: `asked` (a top-left corner) if given, then
/// eight directions (NE, E, SE, NW, W, SW, N, S) on three rings, the box's
/// nearest corner or edge `gap` beyond anchor_r on the first ring and one
/// box height plus `gap` further on each next one. The first candidate with
/// no overlap with `discs` and `placed` inside `view` wins; if none, the
/// one of least weighted overlap (discs count twice as much as labels,
/// leaving the view most), moved inside the view.
LabelBox PlaceLabel(const Eigen::Vector2f& anchor, float anchor_r, float w, float h, float gap,
                    const std::optional<Eigen::Vector2f>& asked, const std::vector<KeepClear>& discs,
                    const std::vector<LabelBox>& placed, const LabelBox& view);

}  // namespace mrsim::render::internal
