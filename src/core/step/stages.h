// The stages of one step (Simulator::step calls them in this order), each a free function
// of (const Model&, State&) in the style of MuJoCo's mj_step: the signature shows what may
// change. Each stage is one file of this folder and one entry of the Stage enum
// (core/profile.h), so the profile and the code use the same names.
#pragma once
#include "core/profile.h"

namespace facet {

class Model;
struct State;
struct Workspace;

// wall_motion.cpp: poses and velocities of kinematic walls at state.time.
void moveWalls(const Model& model, State& state);
// kick.cpp: v += f/m dt/2 and L += tau dt/2 for moving bodies, then w from L.
void halfKick(const Model& model, State& state);
// drift.cpp: x += v dt and the free rotation of q over dt; advances time and step.
void drift(const Model& model, State& state);
// collide.cpp: broadphase, narrowphase and exact manifolds into ws.pairs and ws.points;
// updates state.contact_normal. Throws BlowUpError on an overlap past the guard.
void collide(const Model& model, State& state, Workspace& ws, Profile* profile);
// contact_forces.cpp: the contact laws on ws.pairs; springs in state.history; replaces
// state.f and state.tau by the contact forces and counts the walls' work.
void contactForces(const Model& model, State& state, Workspace& ws);
// body_forces.cpp: gravity.
void bodyForces(const Model& model, State& state);
// guards.cpp: throws BlowUpError naming the body, the time and the reason.
void checkStepLength(const Model& model, const State& state);  // before a step moves
void checkGuards(const Model& model, const State& state, const Workspace& ws);  // after

}  // namespace facet
