// The Box2D world of one episode: static circle bodies for the poles and a kinematic
// circle for the robot.
//
// Promise: built from a PoleMap when an episode starts and dropped when it ends; pole
// body i carries user data i + 1 (0 marks the robot), so ray and AABB queries report
// pole ids. Box2D headers stay out of this header. The World refers to the map (it does
// not copy it): the map must outlive the World, and a temporary map does not compile
// (`World w(envs.train(k).map, {})` would dangle; name the Environment first).
#pragma once

#include <memory>
#include <vector>

#include "sim/pole_map.h"

class b2World;
class b2Body;
class b2Fixture;

namespace amm {

struct WorldDef {
  double pole_radius = 0.1;   // m
  double robot_radius = 0.3;  // m
  void validate() const;      // both radii positive and finite
};

class World {
 public:
  World(const PoleMap& map, const WorldDef& def);
  World(const PoleMap&& map, const WorldDef& def) = delete;  // would dangle
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  const PoleMap& map() const { return map_; }
  const WorldDef& def() const { return def_; }
  int pole_count() const { return static_cast<int>(map_.size()); }
  Vec2 pole(int id) const { return map_.poles[static_cast<std::size_t>(id)].pos(); }

  // Ids of the poles whose centres lie within `radius` of `p`, found through Box2D's
  // broad phase (one AABB query); in ascending id order unless `sorted` is false.
  void poles_near(Vec2 p, double radius, std::vector<int>& out, bool sorted = true) const;
  // The robot's disc placed at `p` overlaps no pole.
  bool is_free(Vec2 p) const;

  void set_robot(const Pose2& pose);
  Pose2 robot() const { return robot_pose_; }

  b2World& box2d() const { return *world_; }
  // Pole id of a fixture, or -1 for the robot's own fixture.
  static int pole_of(const b2Fixture* fixture);

 private:
  const PoleMap& map_;
  WorldDef def_;
  std::unique_ptr<b2World> world_;
  b2Body* robot_ = nullptr;
  Pose2 robot_pose_;
};

}  // namespace amm
