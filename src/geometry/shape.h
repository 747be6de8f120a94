// Particle and wall shapes in their body frame (centre of mass at the origin, principal
// axes): spheres, discs (2D), convex polyhedra swept by a rounding radius, planes. Units: SI.
#pragma once
#include <string>

#include "geometry/errors.h"
#include "geometry/polyhedron.h"

namespace facet {

enum class ShapeType {
  Sphere,      // a point swept by sweep_radius; closed-form contacts
  Polyhedron,  // its core swept by sweep_radius, the rounding (0 = sharp)
  Plane,       // half-space {x : n . x <= 0} in the body frame (n = +z); walls only
  Disc,        // 2D only: a cylinder with its axis along y, touching others as the circle of
               // sweep_radius in the x-z plane (a sphere's contacts), with a cylinder's inertia
};

// Spheres and discs: contacts of a point swept by sweep_radius (the closed forms).
inline bool isRound(ShapeType t) {
  return t == ShapeType::Sphere || t == ShapeType::Disc;
}

struct Shape {
  std::string name;
  ShapeType type = ShapeType::Sphere;
  // Every shape is a core (a point for a sphere, a convex polyhedron) swept by a sphere of
  // this radius: a sphere's radius, a polyhedron's rounding (Bullet's margin) (m).
  double sweep_radius = 0;
  ConvexPolyhedron core;       // body frame: centre of mass at the origin, principal axes
  double bounding_radius = 0;  // radius of the bounding sphere about the origin (m)
  double volume = 0;           // (m^3)
  Vec3 inertia_per_density = Vec3::Zero();  // principal moments / density (m^5)
  bool thin = false;  // a flat polygon (triangle-mesh wall piece); both sides solid
  // Where the body frame sits in the frame the shape was given in (a mesh file's): columns
  // are the principal axes in input coordinates, input_com the centre of mass there (m).
  // Rotations in a scene act in the input frame: q_body = q_scene * Quat(input_axes).
  Mat3 input_axes = Mat3::Identity();
  Vec3 input_com = Vec3::Zero();
};

// How far shape `s`, rotated by q, reaches from its centre along the unit direction n (m):
// the support function of its core plus the sweep radius (a plane's is 0).
double extentAlong(const Shape& s, const Quat& q, const Vec3& n);

// Shapes in their body frame. Sphere and rounded/sharp polyhedra are centred on their
// centre of mass with principal axes; polyhedra passed here are re-centred and rotated.
Shape makeSphere(double radius, const std::string& name = "sphere");
// A disc for 2D scenes: a cylinder of the given thickness with its axis along y (the 2D
// mode's rotation axis); it touches others as the circle of `radius` in the x-z plane.
Shape makeDisc(double radius, double thickness, const std::string& name = "disc");
// `core` in any frame; the shape's body frame is its principal frame. `to_body` receives the
// rotation R and offset c with x_body = R^T (x_input - c).
Shape makePolyhedron(const ConvexPolyhedron& core, double rounding, const std::string& name,
                     Mat3* to_body_R = nullptr, Vec3* to_body_c = nullptr);
Shape makePlane(const std::string& name = "plane");
Shape makeBox(const Vec3& half_extents, const std::string& name = "box");  // sharp box wall
Shape makeTriangle(const Vec3& a, const Vec3& b, const Vec3& c,
                   const std::string& name = "triangle");

}  // namespace facet
