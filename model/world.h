// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// The particle world: particles, parameters, external forces and the step
/// with its divergence guard. Not thread-safe: SolverHost owns a World on
/// its thread and is the only one that touches it while it runs.

#include "force_field.h"
#include "integrators.h"
#include "params.h"
#include "particles.h"
#include "solids.h"
#include "timeline.h"

#include <memory>
#include <functional>
#include <string>
#include <vector>

namespace surfel::model {

/// A user spring pulling one particle towards a fixed anchor point.
struct Spring {
    ParticleId id = 0;
    Vec3 anchor = Vec3::Zero();
    double stiffness = 1;   ///< (epsilon / r0^2)
};

/// A stretching rule left running near a pulled particle for a while: the
/// region a tool pulled (Stretch) keeps its openings filled while it moves
/// and settles. Particles are made within `reach` of the segment from
/// `from` to where the particle is now. It lives in memory only (a scene
/// file does not keep it) and ends at step `until`, or later while the
/// region still moves (up to `latest`), when the particle is gone, or when
/// undo puts a world back (clearLocalStretches).
struct LocalStretch {
    ParticleId around = 0;
    Vec3 from = Vec3::Zero();
    double reach = 0;   ///< (length)
    StretchRule rule;
    std::uint64_t until = 0;   ///< the world's step count at which it may end ...
    std::uint64_t latest = 0;  ///< ... and runs on while the region moves, up to this (none when below until)
    double restSpeed = 1e-3;   ///< (r0 / tau) the region is at rest when nothing in it is faster
    int every = 4;             ///< steps between passes
};

struct StepResult {
    bool ok = true;
    std::string error;        ///< why the step was rolled back
    double potential = 0;     ///< potential energy at the start of the step
    double kinetic = 0;       ///< kinetic energy after the step
    double maxForce = 0;      ///< largest |f| on a free particle at the start
    int clamped = 0;          ///< particles whose displacement hit maxStep
    int created = 0;          ///< particles made by the creation rules after the step
    int deleted = 0;          ///< particles removed by erasers, crowding or the timeline
    int asleep = 0;           ///< particles asleep after the step (sleeping on)
    int fellAsleep = 0, woke = 0;   ///< changes this step (the potential leaves out pairs of two sleepers)
    bool creationCapped = false;    ///< the creation rules wanted more particles than one step may make
};

/// No step makes a world larger than this (creation rules stop there).
inline constexpr std::size_t kMaxParticles = 5'000'000;

class World {
public:
    World();
    explicit World(const Params& p);
    World(const World& other);
    World& operator=(const World& other);
    World(World&&) = default;
    World& operator=(World&&) = default;

    const Params& params() const { return m_params; }
    /// Applies new parameters; returns the problems (and keeps the old
    /// parameters) if they are invalid.
    std::vector<std::string> setParams(const Params& p);

    ParticleSet& particles() { return m_particles; }
    const ParticleSet& particles() const { return m_particles; }
    /// Call after adding, removing or moving particles from outside step().
    void touch();
    /// Call after moving particles from outside step() when none was added,
    /// removed or reordered: the integrator starts afresh, while the
    /// neighbour list stays until a particle moves farther than its skin
    /// covers (a fit holding every particle to its surface every few steps
    /// rebuilt the list each time for moves of a few hundredths of r0).
    void moved();

    /// The step actually taken is params().dt times this (the divergence
    /// guard lowers it; the scene's own dt stays as the user set it).
    void setDtScale(double scale) { m_dtScale = scale; }
    double dtScale() const { return m_dtScale; }
    /// The step taken, in the scene's time unit tau (Params::units).
    double effectiveDt() const { return m_params.dt * m_dtScale; }
    /// The same in absolute time: what the integrator advances by.
    double timeStep() const { return effectiveDt() * m_params.units().time; }

    ParticleId add(const ParticleInit& init) { touch(); return m_particles.add(init); }
    bool remove(ParticleId pid);

    std::vector<Spring>& springs() { return m_springs; }
    const std::vector<Spring>& springs() const { return m_springs; }
    /// Moves the anchors of the springs on moved particles with them (each
    /// id with its displacement): a particle a tool moves by hand takes its
    /// spring along, so the spring holds it where it was put.
    void carrySprings(const std::vector<std::pair<ParticleId, Vec3>>& moved);
    /// Lets held particles go: removes the springs on `ids`, or every
    /// spring when `ids` is empty, and wakes the world so it relaxes what
    /// they held. Returns how many springs went.
    int releaseSprings(const std::vector<ParticleId>& ids = {});

    // solids (paper section 6.2)
    const std::vector<Solid>& solids() const { return m_solids; }
    /// Adds a solid (with a fresh id unless it has one that is free); returns its id.
    std::uint32_t addSolid(Solid s);
    bool removeSolid(std::uint32_t id);
    /// Replaces every solid (undo); fresh ids continue past the largest.
    void setSolids(std::vector<Solid> solids);

    /// Starts a local stretching rule, or replaces the one around the same particle.
    void setLocalStretch(const LocalStretch& r);
    void clearLocalStretches() { m_localStretches.clear(); }
    /// Springs a tool holds particles by while its stroke lasts (Stretch
    /// holds the tent it pulled between two pointer events). Like the local
    /// stretches they live in memory only, and undo clears them.
    std::vector<Spring>& tethers() { return m_tethers; }
    const std::vector<Spring>& tethers() const { return m_tethers; }
    /// Lets the tethers go gradually: their stiffness falls linearly to zero
    /// over the next `steps` steps, and then they are gone.
    void fadeTethers(std::uint64_t steps);
    /// The factor the tethers' stiffness has now (1 until they fade).
    double tetherStrength() const;
    /// Makes the tethers springs of the world, at their anchors and
    /// stiffness (a spring the particle had is replaced): what a tool held
    /// stays held, saved with the scene and undone with the stroke.
    void keepTethers();
    void clearTethers() {
        m_tethers.clear();
        m_tethersFadeFrom = m_tethersFadeUntil = 0;
    }
    const std::vector<LocalStretch>& localStretches() const { return m_localStretches; }
    /// The solid with this id, or nullptr.
    Solid* solid(std::uint32_t id);
    const Solid* solid(std::uint32_t id) const;
    /// Moves a solid; a mover carries the particles it holds rigidly (on its
    /// first move it grabs those inside it).
    void placeSolid(std::uint32_t id, const Vec3& position, const Quat& frame);
    /// A mover lets go of what it holds.
    void releaseSolid(std::uint32_t id);

    // timeline
    Timeline& timeline() { return m_timeline; }
    const Timeline& timeline() const { return m_timeline; }
    /// Timeline steps played so far; the timeline acts while playing.
    std::uint64_t timelineClock() const { return m_clock; }
    void setTimelineClock(std::uint64_t c) { m_clock = c; }
    bool playing() const { return m_playing; }
    void setPlaying(bool on) { m_playing = on; }
    bool timelineDone() const { return m_clock > m_timeline.end(); }
    /// Applies one timeline action now.
    int apply(const TimelineAction& a);

    /// Wakes every sleeper (parameters changed, or an edit the world cannot see).
    void wakeAll();

    /// Particles made and removed by the world's own rules since it was made.
    std::uint64_t createdCount() const { return m_created; }
    std::uint64_t deletedCount() const { return m_deleted; }
    /// Steps whose creation rules hit the per-step cap (see applyCreation).
    std::uint64_t cappedSteps() const { return m_cappedSteps; }

    /// One time step. A step that produces a non-finite state is undone and
    /// reported (ok = false); the world is then exactly as before it.
    StepResult step();
    std::uint64_t stepCount() const { return m_steps; }
    /// Threads the last steps ran on (the solver's measured choice unless the
    /// parameters fix it), and how often that choice changed.
    int stepThreads() const { return m_field.threadsFor(m_particles.size()); }
    int threadSwitches() const { return m_field.governor().switches(); }
    /// Restores the counter of a saved world (creation passes run every N of its steps).
    void setStepCount(std::uint64_t n) { m_steps = n; }
    std::uint64_t rolledBack() const { return m_rolledBack; }
    /// Result of the most recent step.
    const StepResult& lastStep() const { return m_last; }

    /// Internal + external potential energy of the current state.
    double potentialEnergy();
    double kineticEnergy() const;
    double totalEnergy() { return potentialEnergy() + kineticEnergy(); }
    /// Forces (internal + external, no damping) at the current state.
    void forces(ForceResult& out);
    /// The same at another configuration of these particles (Jacobian probes).
    void forcesAt(const ConfigView& c, ForceResult& out) { evaluate(c, out); }

    ForceField& forceField() { return m_field; }

private:
    /// step() without its timing: the governor of the thread count is told how long each took.
    StepResult advance();
    void externalForces(const ConfigView& c, ForceResult& out) const;
    void evaluate(const ConfigView& c, ForceResult& out);
    void reorderIfStale();
    void advanceTimeline();
    void markFrozen();
    void applySolids(StepResult& res);
    std::vector<ParticleId> trappedBetweenShapers() const;
    void applyHeat();
    void applyCreation(StepResult& res);
    void applyLocalStretches(double minHeat, const std::function<void(std::size_t)>& spend, std::size_t& budget);
    /// Whether nothing within a local stretch's region moves faster than its rest speed.
    bool regionAtRest(const LocalStretch& r) const;
    // sleeping
    void noticeOutsideChanges(StepResult& res);
    void wakeNearSolids(StepResult& res);
    void wakeByMotion(StepResult& res);
    void updateSleep(StepResult& res);
    bool wake(int i);

    Params m_params;
    ParticleSet m_particles;
    std::vector<Spring> m_springs, m_tethers;
    std::uint64_t m_tethersFadeFrom = 0, m_tethersFadeUntil = 0;   ///< no fade when equal
    std::vector<Solid> m_solids;
    std::vector<LocalStretch> m_localStretches;
    std::uint32_t m_nextSolidId = 1;
    Timeline m_timeline;
    std::uint64_t m_clock = 0;
    bool m_playing = false;
    std::uint64_t m_created = 0, m_deleted = 0, m_cappedSteps = 0;
    ForceField m_field;
    std::unique_ptr<Integrator> m_integrator;
    ForceResult m_start;
    Motion m_next;
    StepResult m_last;
    std::uint64_t m_steps = 0, m_rolledBack = 0;
    double m_dtScale = 1;
    std::vector<std::uint8_t> m_mover;   ///< this step: moved from outside, or new (wakes sleeping neighbours)
    std::vector<Vec3> m_removedAt;       ///< removed from outside since the last step (their neighbours wake)
};

}  // namespace surfel::model
