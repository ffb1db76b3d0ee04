// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// @file
/// The Reeb graph of a scalar function on a closed triangle mesh at L quantisation levels, and the
/// part segmentation derived from it (paper §III; Berretti, Del Bimbo, Pala, "3D Mesh
/// Decomposition using Reeb Graphs", Image and Vision Computing 27(10), 2009).
///
/// The function f (the normalised integral geodesic μ in partgrasp) is linear on each triangle.
/// Level boundaries l_k = k / L cut the surface into bands; every triangle that crosses a boundary
/// is split along the isoline, so each piece of the surface lies in exactly one band. A Reeb node is
/// a connected component of one band; a Reeb edge joins components of neighbouring bands that share
/// an isoline segment. Nodes therefore carry exact areas, centroids and boundary lengths rather than
/// per-vertex approximations.

#include <array>
#include <string>
#include <vector>

#include "partgrasp/common/types.hpp"

namespace partgrasp::reeb {

/// @brief One connected component of one level band.
struct ReebNode {
  Index level = 0;           ///< band index in [0, L)
  double f_min = 0.0;        ///< range of f over the component (clipped to its band)
  double f_max = 0.0;
  double area = 0.0;         ///< exact area of the (split) surface in the component
  std::array<double, 3> centroid{0, 0, 0};
  std::vector<Index> vertices;  ///< mesh vertices whose value lies in this component
};

/// @brief Adjacency between components of neighbouring bands (lower level first).
struct ReebEdge {
  Index lower = 0;
  Index upper = 0;
  double boundary_length = 0.0;  ///< length of the isoline they share
};

/// @brief The Reeb graph and the maps from mesh elements to its nodes.
struct ReebGraph {
  Index levels = 0;
  std::vector<ReebNode> nodes;  ///< ordered by (level, first face)
  std::vector<ReebEdge> edges;  ///< ordered by (lower, upper)
  VectorXd vertex_value;        ///< the function the graph was built from (per vertex)
  IndexVector vertex_node;      ///< node of each mesh vertex
  IndexVector face_node;        ///< node holding the largest share of each face's area
  /// Face pieces after splitting: piece_face[i] is the face, piece_node[i] its node, piece_area[i]
  /// its area. Per-face labels of any grouping of nodes are derived from these exactly.
  IndexVector piece_face;
  IndexVector piece_node;
  VectorXd piece_area;
  /// The isolines themselves: the midpoint and length of every isoline segment (one per face a
  /// level boundary crosses) and the Reeb edge it belongs to.
  Vertices isoline_points;
  VectorXd isoline_length;
  IndexVector isoline_edge;
};

/// @brief Builds the Reeb graph of `f` (one value per vertex, any range) at `levels` bands over
/// [min f, max f]. Values that fall exactly on a level boundary are moved up by a relative 1e-9
/// (simulation of simplicity), so no isoline passes through a vertex. Requires a closed
/// 2-manifold (GeometryError otherwise), finite f of the right length and levels in [1, 4096]
/// (InvalidInputError otherwise).
ReebGraph build_reeb_graph(const VertexRef& vertices, const FaceRef& faces, const VectorXd& f,
                           Index levels);

/// @brief Options of the merge filter that turns Reeb nodes into parts.
struct PartOptions {
  /// Parts smaller than this fraction of the surface area are merged into the neighbour they
  /// share the longest boundary with (tiny regions must not survive as parts).
  double min_part_area = 0.01;
  /// At a split (merge) node, the continuation whose isoline is at least this many times longer
  /// than every other stays in the same part as the node; otherwise every branch starts a part.
  /// 2 separates a cup's handle from its body but keeps a human's shoulders a junction.
  double dominance_ratio = 2.0;
  /// Junctions between parts are kept only where a concave crease runs along them: the mean
  /// concave dihedral angle (radians) over the nodes within `concavity_window` levels on both
  /// sides, per unit of junction length. Flatter junctions are merged, flattest first. 0 keeps
  /// every junction.
  double concavity_threshold = 0.4;
  Index concavity_window = 3;
  /// When > 0 (default), each concave crease is instead attributed to the nearest current junction isoline
  /// within this distance (a fraction of the bounding-box diagonal), so that a crease counts for
  /// the one junction it runs along and not for its neighbours (a leg's joint does not keep two
  /// halves of a table top apart); `concavity_window` is then unused.
  double concavity_radius = 0.08;
  /// Weight each concave edge by how well it runs along the level sets (|sin| of its angle to
  /// the gradient), so creases crossing a junction count less than creases following it.
  bool concavity_along_levels = false;
  /// Two adjacent parts are merged when at least this share of their area lies within
  /// `thin_wall_thickness` of the other part across the material (vertex normals anti-parallel
  /// within 60°): the two sides of one thin wall, such as a cup's inside and outside, which μ's
  /// level sets separate at the rim. 0 disables the rule.
  double thin_wall_share = 0.5;
  /// With `concavity_radius` > 0: give each crease to the narrowest junction (shortest isoline)
  /// within the radius instead of the nearest, so that the crease around a protrusion's base
  /// counts for the protrusion's own junction and not for a wide junction that passes close by.
  bool concavity_to_narrowest = false;
  /// With `concavity_radius` > 0 and not `concavity_to_narrowest`: give each crease edge to the
  /// junction isoline point minimising d * girth^alpha (d its distance, girth the junction's
  /// isoline length), alpha this exponent. 0 is the plain nearest junction; large alpha tends to
  /// `concavity_to_narrowest`. Between them a crease ringing a protrusion's base goes to the
  /// protrusion's own narrow junction although a wide junction's isoline passes nearer to part of
  /// it, while a crease lying on a junction (d -> 0) stays with that junction. 1 by default
  /// (PartOptions is the C++ default of partgrasp.segment).
  double concavity_girth_exponent = 1.0;
  /// At a merge of comparable branches (a loop closing), start a new part instead of joining
  /// every branch into one; the concavity criterion then erases the junctions without a crease
  /// (the middle of a handle) and keeps those with one (where a handle meets a body).
  bool merge_starts_part = false;
  /// At a merge, count only the lower branches for which the merge node is a continuation (their
  /// only upper neighbour, or the dominant one by `dominance_ratio`), the same test a single-down
  /// node passes to join the part below it. A thin side branch of a wide region (the rim region
  /// where a cup's handle rejoins the body) then follows the handle it merges with instead of
  /// joining handle and body into one part. Falls back to every branch when none qualifies.
  bool merge_follows_continuations = true;
  /// Largest wall thickness the rule considers, as a fraction of the bounding-box diagonal.
  double thin_wall_thickness = 0.06;
  /// The concavity criterion never merges two parts that each hold a tip (a maximum of f: the
  /// end of a protrusion, where μ peaks), so that a part stays a chain of the Reeb graph with at
  /// most one end (issue 3; Berretti, Del Bimbo, Pala 2009: parts run between critical nodes).
  /// Without it, two legs whose hip creases lie nearer the isoline above the crotch than their
  /// own junctions are fused through the crotch region into one part.
  bool flat_merge_keeps_tips_apart = true;
  /// With `flat_merge_keeps_tips_apart`: only maxima of at least this topological persistence
  /// count as tips, as a fraction of f's range (the f drop from the maximum to the saddle where its
  /// branch joins a branch with a higher maximum: the elder rule of Edelsbrunner, Letscher and
  /// Zomorodian 2002, on the Reeb graph's superlevel-set components). A protrusion's end (a leg, a
  /// tail: 10-22 of 24 levels on the built-in objects) is a tip; the corner bumps of a table top
  /// (1-3 levels) are not, so the halves of a top still merge. 0 counts every maximum. 0.34 (more
  /// than 8 of 24 levels) lies in the gap between the two groups on the built-in objects.
  double tip_persistence = 0.34;
  /// A split keeps separating the branches it separated before a small part above it was
  /// absorbed: the absorbed branch still counts in the split test of its siblings, so absorbing a
  /// table top's corner cap does not make the leg beside it a continuation of the top. Off by
  /// default: whether a cap forms at all depends on μ's fine detail, so with it the built-in
  /// table's leg boundaries moved between a pose and its rotated copy (area agreement 0.92).
  bool splits_count_absorbed = false;
  /// When > 0: a node that continues the part below it (one lower neighbour, which it
  /// continues) starts a part instead when the isoline below that neighbour is at least this
  /// many times longer than the isoline between them: an abrupt narrowing of the level set
  /// (Berretti, Del Bimbo, Pala 2009 split parts where the level-set boundary changes, not only
  /// where its cardinality does). Unlike `splits_count_absorbed` this reads only lengths of the
  /// isolines, not whether a tiny sibling formed. Only where the branch above reaches at least
  /// `tip_persistence` of the levels (a protrusion begins; or see `narrowing_elongation`): a
  /// protrusion's rounded end or a chair back's knob, where the rings also shrink, stays in its
  /// part. 0 disables; the default 2 is `dominance_ratio`'s value, taken over untuned.
  double narrowing_ratio = 2.0;
  /// The narrowing rule also applies where the branch above falls short of `tip_persistence`
  /// levels but is longer than it is wide: the path through its nodes' centroids from the
  /// narrowing to its top is at least the diameter (isoline length / π) of the isoline there.
  /// Levels are μ units, normalised by μ's range, so a short limb on an object whose other
  /// limbs are long (a 0.045 m tail beside 0.08 m legs: 6 levels above its narrowing) spans
  /// few levels; its elongation does not depend on the others. A rounded end or a knob, about
  /// as long as its radius, still stays in its part. Once per chain: not where the part below
  /// was itself started by a narrowing (built-in fourleg 3's rump, then its tail).
  bool narrowing_elongation = true;
  /// A part that is one Reeb node between critical events (one lower neighbour in another part,
  /// upper neighbours all in other parts) joins the part below: its two events lie within one
  /// quantisation band, i.e. closer than the Reeb graph resolves, so they are one event split by
  /// where a band boundary fell (Berretti, Del Bimbo, Pala 2009: parts are chains between critical
  /// nodes, and a one-band chain has no interior). Example: SHREC'07 human 4, whose shoulder
  /// saddle lies just below a band boundary with fast-marching μ and just above it with exact μ.
  bool merge_one_level_parts = true;
  /// When > 0 and no adjacent pair passes the thin-wall test: two parts that are not adjacent
  /// but have `thin_wall_share` of their area across a wall thinner than this (a fraction of the
  /// bounding-box diagonal) from each other merge together with the part adjacent to both that
  /// shares the longest boundary with them: a cup's inside and outside, kept apart by the band
  /// round a rounded rim, which is a part of its own. 0 disables. 0.1: the walls of SHREC'07
  /// cups 22 and 24 are 6-10 % of their diagonal (partgrasp.segment).
  double thin_wall_bridge_thickness = 0.1;
  /// A Reeb node that both closes a loop (a lower neighbour in another part whose edge lies on a
  /// cycle of the Reeb graph) and starts a branch (an upper neighbour in another part), with one
  /// of each and its own part passing through, holds two critical events within one band: the
  /// split where a handle's second arm leaves the body and the merge where the two arms meet.
  /// At finer quantisation they separate (built-in cups 4 and 9 at 28 levels) into the split,
  /// then the loop's closure at the handle's top, where the existing merge rule joins the arms
  /// into one part (issue 3: loops survive). So the two branches form one part, and their two
  /// edges to the node count as one junction: in the part graph (cycle rank stays the genus) and
  /// in the concavity criterion (crease and length summed over both). Fires only on a Reeb cycle,
  /// so genus-0 shapes are unaffected.
  bool resolve_loop_crossings = true;
  /// When > 0: the concavity criterion judges each junction on its refined boundary instead of
  /// μ's isoline: the parts' faces, every boundary moved onto the minimum cut of
  /// refine_boundaries with this band width (boundary radii) and `junction_cut_convex_eta`
  /// (Katz & Tal 2003, §4), and the score is the concave crease (Σ dihedral × length) over the
  /// mesh edges of that boundary per unit of its length. The cut follows a concave crease where
  /// the band holds one, so the score reads the crease where the limb meets the body wherever
  /// μ's level boundary fell; the isoline score moves with the level boundary (a change of μ
  /// under 0.01 of its range moved built-in chair 4's seat/back junction from 0.437 to 0.375,
  /// across the 0.4 threshold). 0: the isoline score (`concavity_radius`, ...).
  double junction_cut_band_width = 0.0;
  /// Katz & Tal's η of convex edges for the cut of `junction_cut_band_width`.
  double junction_cut_convex_eta = 0.03;
  /// With `junction_cut_band_width`: the crease of a junction is every concave edge within
  /// `concavity_radius` attributed to the nearest cut (d × girth^`concavity_girth_exponent`),
  /// not only the cut's own edges.
  bool junction_cut_attribute = false;
  /// With `junction_cut_band_width`: the cuts as refine_boundaries takes them (each pair on the
  /// labels the previous left, refusals kept), not each pair's own from the filter's labels.
  bool junction_cut_sequential = false;
  /// With `junction_cut_sequential`: a pair whose cut refine_boundaries refuses (the cut would
  /// disconnect a part or change the part graph, so the labels keep the pair's boundary: μ's
  /// isoline, wherever the crease lies) is also judged on that cut, and keeps the higher of the
  /// two scores, when the cut runs along a crease itself (the concave crease on its own edges is
  /// at least `concavity_threshold` per unit of its length). With `junction_cut_attribute` the
  /// cut counts the creases within `concavity_radius` that no other pair's boundary is nearer
  /// (d × girth) to, the boundaries attributed among themselves as before: a crease along a
  /// boundary of the labels stays that boundary's. The refusal is about applying
  /// the cut to the labels, not about where the surface folds. Built-in fourleg 9: a hind leg's
  /// crease passes within a face of the border of the rump's part, so its cut, which runs along
  /// it, would make the leg adjacent to the rump and is refused; on its isoline the junction
  /// scored 0.246 (threshold 0.4), on the cut 0.521. A refused cut across flat surface (two
  /// halves of a table top, SHREC'07 143: 0.14 on its own edges) is not read.
  bool junction_cut_refused_on_cut = true;
  /// With `junction_cut_attribute`: a concave edge between two parts (after the cuts) counts for
  /// their junction only, one inside a part only for a junction of that part.
  bool junction_cut_own_part = false;
  /// With `junction_cut_attribute`: per unit of the length of the curve through the cut edges'
  /// midpoints instead of the edges' own (zigzag) length.
  bool junction_cut_curve_length = false;
  /// With `junction_cut_band_width`: before the junctions are judged, a part whose area after
  /// the cuts is under `min_part_area` is absorbed by the neighbour it shares the longest cut
  /// with, as the small-part rule absorbs one by its Reeb area.
  bool junction_cut_small_parts = false;
  /// With `junction_cut_band_width`: the cuts are taken once, when the junctions are first judged,
  /// and after a merge a pair's cut is the union of its members' (parts only unite then), instead
  /// of taking every cut again after every merge.
  bool junction_cut_once = false;
};

/// @brief A part: a group of Reeb nodes forming a chain between critical nodes.
struct Part {
  std::vector<Index> nodes;
  double area = 0.0;
  double relative_area = 0.0;
  double f_min = 0.0;
  double f_max = 0.0;
  std::array<double, 3> centroid{0, 0, 0};
  std::array<double, 3> principal_axis{0, 0, 0};  ///< first PCA axis of the part's surface
  std::array<double, 3> extents{0, 0, 0};  ///< extent along the three PCA axes, largest first
  Index n_vertices = 0;
};

/// @brief Adjacency between parts; `junctions` counts separate boundary loops (one per Reeb edge
/// between them: a cup's handle meets the body twice, so the part graph keeps the loop).
struct PartEdge {
  Index a = 0;
  Index b = 0;
  Index junctions = 0;
  double boundary_length = 0.0;
};

/// @brief The segmentation: labels, parts and their graph.
struct PartSegmentation {
  IndexVector node_part;    ///< part of each Reeb node
  IndexVector vertex_part;  ///< part of each mesh vertex
  IndexVector face_part;    ///< part holding the largest share of each face's area
  std::vector<Part> parts;  ///< ordered by decreasing area
  std::vector<PartEdge> edges;
  Index merged_small_parts = 0;  ///< how many parts the small-region filter absorbed
  Index merged_flat_junctions = 0;  ///< how many junctions the concavity criterion removed
  Index merged_thin_walls = 0;  ///< how many junctions the thin-wall rule removed
  /// One line per merge, in order: which rule merged which two parts (their area shares, f ranges
  /// and tips) and its score, so a wrong part can be traced to the step that made it.
  std::vector<std::string> merge_log;
};

/// @brief Runs the merge filter on a Reeb graph built from the same mesh and function.
PartSegmentation segment_parts(const VertexRef& vertices, const FaceRef& faces,
                               const ReebGraph& graph, const PartOptions& options);

}  // namespace partgrasp::reeb
