#include "sim/world.h"

#include <box2d/box2d.h>

#include <algorithm>

#include "core/def_check.h"

namespace amm {

namespace {
// User data: pole id + 1; 0 is the robot.
class CollectPoles final : public b2QueryCallback {
 public:
  explicit CollectPoles(std::vector<int>& out) : out_(out) {}
  bool ReportFixture(b2Fixture* fixture) override {
    const int id = World::pole_of(fixture);
    if (id >= 0) out_.push_back(id);
    return true;
  }

 private:
  std::vector<int>& out_;
};
}  // namespace

int World::pole_of(const b2Fixture* fixture) {
  // Box2D 2.4 has no const GetUserData().
  return static_cast<int>(const_cast<b2Fixture*>(fixture)->GetUserData().pointer) - 1;
}

void WorldDef::validate() const {
  check_positive(pole_radius, "world.pole_radius");
  check_positive(robot_radius, "world.robot_radius");
}

World::World(const PoleMap& map, const WorldDef& def)
    : map_(map), def_(validated(def)), world_(std::make_unique<b2World>(b2Vec2(0.0f, 0.0f))) {
  b2CircleShape circle;
  circle.m_radius = static_cast<float>(def_.pole_radius);
  b2BodyDef body_def;
  body_def.type = b2_staticBody;
  b2FixtureDef fixture_def;
  fixture_def.shape = &circle;
  for (std::size_t i = 0; i < map_.size(); ++i) {
    body_def.position.Set(map_.poles[i].x, map_.poles[i].y);
    b2Body* body = world_->CreateBody(&body_def);
    fixture_def.userData.pointer = static_cast<uintptr_t>(i + 1);
    body->CreateFixture(&fixture_def);
  }
  b2BodyDef robot_def;
  robot_def.type = b2_kinematicBody;
  robot_ = world_->CreateBody(&robot_def);
  b2CircleShape robot_shape;
  robot_shape.m_radius = static_cast<float>(def_.robot_radius);
  b2FixtureDef robot_fixture;
  robot_fixture.shape = &robot_shape;
  robot_fixture.isSensor = true;  // it never pushes poles; collisions are checked explicitly
  robot_fixture.userData.pointer = 0;
  robot_->CreateFixture(&robot_fixture);
}

World::~World() = default;

void World::poles_near(Vec2 p, double radius, std::vector<int>& out, bool sorted) const {
  out.clear();
  b2AABB box;
  box.lowerBound.Set(static_cast<float>(p.x - radius), static_cast<float>(p.y - radius));
  box.upperBound.Set(static_cast<float>(p.x + radius), static_cast<float>(p.y + radius));
  CollectPoles collect(out);
  world_->QueryAABB(&collect, box);
  const double r2 = radius * radius;
  out.erase(std::remove_if(out.begin(), out.end(), [&](int id) { return (pole(id) - p).norm2() > r2; }), out.end());
  if (sorted) std::sort(out.begin(), out.end());
}

bool World::is_free(Vec2 p) const {
  const double clearance = def_.robot_radius + def_.pole_radius;
  thread_local std::vector<int> near;
  poles_near(p, clearance, near, /*sorted=*/false);
  // poles_near keeps centres within `clearance` inclusive; touching counts as a collision.
  return near.empty();
}

void World::set_robot(const Pose2& pose) {
  robot_pose_ = pose;
  robot_->SetTransform(b2Vec2(static_cast<float>(pose.p.x), static_cast<float>(pose.p.y)),
                       static_cast<float>(pose.theta));
}

}  // namespace amm
