#include "frameplan/render/scene_simulation.h"

#include <chrono>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "frameplan/render/particles/gpu_particles.h"
#include "frameplan/render/particles/particle_renderer.h"
#include "frameplan/render/physics/gpu_world.h"
#include "frameplan/sim/particles/particle_system.h"
#include "frameplan/sim/particles/settings.h"
#include "frameplan/sim/physics/scenes.h"
#include "frameplan/sim/physics/world.h"

namespace frameplan::render {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// "cpu.high" -> ("cpu", "high").
std::pair<std::string, std::string> device_and_level(const std::string& subsystem, const std::string& variant) {
  const std::size_t dot = variant.find('.');
  if (dot == std::string::npos) {
    throw std::invalid_argument(subsystem + ": " + variant + ": expected device.level, e.g. cpu.high");
  }
  std::string device = variant.substr(0, dot), level = variant.substr(dot + 1);
  if (device != "cpu" && device != "gpu") {
    throw std::invalid_argument(subsystem + ": " + variant + ": expected the device cpu or gpu");
  }
  return {device, level};
}

glm::mat4 transform_of(const sim::Vec3& p, const sim::Quat& q) {
  const glm::quat r(static_cast<float>(q.w), static_cast<float>(q.x), static_cast<float>(q.y),
                    static_cast<float>(q.z));
  return glm::translate(glm::mat4(1.0f), glm::vec3(static_cast<float>(p.x), static_cast<float>(p.y),
                                                   static_cast<float>(p.z))) *
         glm::mat4_cast(r);
}

class SceneSimulation final : public FrameSimulation {
 public:
  SceneSimulation(Platform& platform, const scene::SceneSpec& spec, Renderer& renderer)
      : platform_(platform), dt_(1.0 / spec.budget_fps) {
    if (const auto it = spec.effects.find(scene::Subsystem::kPhysics);
        it != spec.effects.end() && !it->second.automatic && it->second.variant != "none" && spec.objects > 0) {
      const auto [device, level] = device_and_level("physics", it->second.variant);
      physics_variant_ = it->second.variant;
      sim::physics::SphereRoomScene room;
      room.bodies = spec.objects;
      room.seed = spec.seed;
      room.room_size_m = renderer.script().room_size();
      room.radius_m = renderer.script().object_radius();
      sim::physics::PhysicsSettings settings;
      settings.level = sim::physics::parse_physics_level(level);
      settings.room_size_m = room.room_size_m;
      try {
        room.check();
        if (device == "gpu") {
          gpu_world_ = std::make_unique<physics::GpuWorld>(platform, settings, sim::physics::sphere_room_bodies(room));
        } else {
          cpu_world_ = std::make_unique<sim::physics::World>(sim::physics::make_sphere_room(room, settings));
        }
      } catch (const std::invalid_argument& e) {
        std::string why = e.what();
        while (!why.empty() && (why.back() == '\n' || why.back() == ' ')) why.pop_back();
        throw std::invalid_argument("physics: the spec's " + std::to_string(spec.objects) +
                                    " objects, as bodies of the drawn objects' bounding radius, do not start apart in "
                                    "the room (" + why + "): fewer objects or a larger room_size");
      }
      transforms_.resize(static_cast<std::size_t>(spec.objects));
    }
    if (const auto it = spec.effects.find(scene::Subsystem::kParticles);
        it != spec.effects.end() && !it->second.automatic && it->second.variant != "none" && spec.particles > 0) {
      const auto [device, level] = device_and_level("particles", it->second.variant);
      particles_variant_ = it->second.variant;
      sim::particles::ParticleSettings settings;
      settings.level = sim::particles::parse_particle_level(level);
      settings.seed = spec.seed;
      settings.room_size_m = renderer.script().room_size();
      if (device == "gpu") {
        gpu_particles_ = std::make_unique<particles::GpuParticleSystem>(platform, settings);
        gpu_particles_->add_emitter(sim::particles::steady_emitter(spec.particles));
      } else {
        cpu_particles_ = std::make_unique<sim::particles::ParticleSystem>(settings);
        cpu_particles_->add_emitter(sim::particles::steady_emitter(spec.particles));
      }
      drawer_.setup(platform, renderer.width(), renderer.height());
      renderer.set_extra_draw([this](const Renderer::ExtraDrawContext& c) {
        drawer_.reset_counters();
        if (gpu_particles_ != nullptr) {
          drawer_.draw(c.framebuffer, c.view_proj, c.eye, particles::ParticleDrawMode::kQuads, *gpu_particles_);
        } else {
          drawer_.draw(c.framebuffer, c.view_proj, c.eye, particles::ParticleDrawMode::kQuads, *cpu_particles_);
        }
        drawn_ = static_cast<std::int64_t>(drawer_.counters().particles_drawn);
        if (c.counters != nullptr) {
          c.counters->draw_calls += static_cast<std::int64_t>(drawer_.counters().draw_calls);
          c.counters->triangles += 2 * drawn_;  // a quad per particle
        }
      });
    }
  }

  SimulationStep step(std::int64_t, Renderer& renderer) override {
    SimulationStep s;
    platform_.make_current();
    if (cpu_world_ != nullptr || gpu_world_ != nullptr) {
      const Clock::time_point t0 = Clock::now();
      if (cpu_world_ != nullptr) {
        cpu_world_->step(dt_);
        for (std::size_t i = 0; i < transforms_.size(); ++i) {
          const auto id = static_cast<sim::physics::BodyId>(i);
          transforms_[i] = transform_of(cpu_world_->position(id), cpu_world_->orientation(id));
        }
        s.contacts = static_cast<std::int64_t>(cpu_world_->contact_count());
        s.bodies = static_cast<std::int64_t>(cpu_world_->body_count());
      } else {
        gpu_world_->step(dt_);
        const std::vector<sim::Vec3> p = gpu_world_->positions();
        const std::vector<sim::Quat> q = gpu_world_->orientations();
        for (std::size_t i = 0; i < transforms_.size() && i < p.size(); ++i) transforms_[i] = transform_of(p[i], q[i]);
        s.contacts = static_cast<std::int64_t>(gpu_world_->contact_count());
        s.bodies = static_cast<std::int64_t>(gpu_world_->body_count());
      }
      s.physics_ms = ms_since(t0);
      renderer.set_object_transforms(transforms_);
      s.objects_moved = true;
    }
    if (cpu_particles_ != nullptr || gpu_particles_ != nullptr) {
      const Clock::time_point t0 = Clock::now();
      if (cpu_particles_ != nullptr) {
        const std::uint64_t before = cpu_particles_->counters().updated;
        cpu_particles_->step(dt_);
        s.particles_updated = static_cast<std::int64_t>(cpu_particles_->counters().updated - before);
        s.particles_live = static_cast<std::int64_t>(cpu_particles_->count());
      } else {
        const std::uint64_t before = gpu_particles_->counters().updated;
        gpu_particles_->step(dt_);  // reads back the live counts: ends with the GPU's work
        s.particles_updated = static_cast<std::int64_t>(gpu_particles_->counters().updated - before);
        s.particles_live = static_cast<std::int64_t>(gpu_particles_->count());
      }
      s.particles_ms = ms_since(t0);
    }
    return s;
  }

  std::int64_t particles_drawn() const override { return drawn_; }
  std::string physics_variant() const override { return physics_variant_; }
  std::string particles_variant() const override { return particles_variant_; }

 private:
  Platform& platform_;
  double dt_;
  std::string physics_variant_, particles_variant_;
  std::unique_ptr<sim::physics::World> cpu_world_;
  std::unique_ptr<physics::GpuWorld> gpu_world_;
  std::vector<glm::mat4> transforms_;
  std::unique_ptr<sim::particles::ParticleSystem> cpu_particles_;
  std::unique_ptr<particles::GpuParticleSystem> gpu_particles_;
  particles::ParticleRenderer drawer_;
  std::int64_t drawn_ = 0;
};

}  // namespace

std::unique_ptr<FrameSimulation> make_scene_simulation(Platform& platform, const scene::SceneSpec& spec,
                                                       Renderer& renderer) {
  return std::make_unique<SceneSimulation>(platform, spec, renderer);
}

}  // namespace frameplan::render
