// Exact contact manifolds of rounded convex polyhedra (a core swept by a sphere).
//
// Bullet gives only a contact direction n; this layer finds every contact point exactly:
// with hA = max over core A of x.n and hB = min over core B, only features of A above
// hB - R and of B below hA + R (R = rA + rB + extra) can touch. That holds for any unit n,
// so an inexact direction only widens the slab. Among those features, each vertex of one
// core is tested against the other core (closest point on a face, edge or vertex), and each
// pair of edges whose closest points are interior to both. A contact exists where the
// distance d < R; its depth is rA + rB - d and its normal points along the closest points.
#pragma once
#include "collision/contact.h"

namespace facet {

// Closest point of the posed core to p. Returns the signed distance (negative inside the
// core), writes the closest point, and the closest feature: kind 0 face, 1 edge, 2 vertex.
double closestOnCore(const PosedPolyhedron& P, const Vec3& p, Vec3& q, int& kind, int& index);

// A lower bound (m) on the distance between segments [p1, p1 + d1] and [p2, p2 + d2] (a =
// |d1|^2 and e = |d2|^2, both > 0): their gap along the direction between the points that
// Ericson's closest-point construction picks (Real-Time Collision Detection, 2005, 5.1.9).
// Any direction's gap bounds the distance from below, so rounding in that construction only
// loosens the bound; it is the distance when those are the closest points; 0 if they meet.
double segmentGap(const Vec3& p1, const Vec3& d1, double a, const Vec3& p2, const Vec3& d2,
                  double e);

// Appends the contact points of A and B whose depth exceeds -extra (m). Returns the count.
// When `gap` is given it receives a lower bound (m) on how far the rounded surfaces are
// apart beyond `extra`: > 0 only when the slab along n already separates the pair (no
// points), 0 otherwise. A pair cannot touch before its bodies have moved that far.
//
// Shortlists carry the search across steps. With `fresh`, the edge-edge search runs in a
// slab wider by kShortlistMargin and writes the vertices and edge pairs that could come within
// R before the bodies have moved that margin relative to each other (edge pairs that pass its
// box tests and whose segments lie within R + margin; vertices in the wider slab within R +
// margin of the other core by a lower bound), and how far (m) the two bodies may move before
// any other vertex or edge pair could come within R. With `reuse` (a shortlist still valid),
// only its features are tested: the same points, without the search. (Cores of more than
// 65 535 edges get no shortlist.)
constexpr double kShortlistMargin = 2.5e-4;  // (m)
struct EdgeShortlist {
  // [0]: A's vertex count << 16 | B's; then A's vertices and B's (ascending), then the edge
  // pairs (edge of A << 16 | edge of B, in that order).
  std::vector<uint32_t> pairs;
  double valid_for = 0;  // (m) of summed travel of the two bodies
};
struct EdgeList {
  const uint32_t* pairs = nullptr;
  int count = 0;
};
int roundedPairContacts(const PosedPolyhedron& A, const PosedPolyhedron& B, const Vec3& n_hint,
                        double extra, std::vector<ContactPoint>& out, double* gap = nullptr,
                        const EdgeList* reuse = nullptr, EdgeShortlist* fresh = nullptr);

// The same points by the first implementation (the baseline of `facet bench hopper`), or,
// with slab = false, by full enumeration: every vertex against the whole other core and
// every pair of edges, whatever the direction (the validation's reference).
int roundedPairContactsReference(const PosedPolyhedron& A, const PosedPolyhedron& B,
                                 const Vec3& n_hint, double extra, std::vector<ContactPoint>& out,
                                 bool slab = true);

// Polyhedron against the half-space {x : n . x <= offset}; normal of the records = n
// (from the particle into the wall).
int planeContacts(const PosedPolyhedron& A, const Vec3& n, double offset, double extra,
                  std::vector<ContactPoint>& out);

// Sharp polyhedra (both radii 0): exact separating-axis test, then the incident face
// clipped against the reference face, depths along the reference normal.
int sharpPairContacts(const PosedPolyhedron& A, const PosedPolyhedron& B,
                      std::vector<ContactPoint>& out);

}  // namespace facet
