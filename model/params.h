// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// Parameters of an oriented-particle world: potentials (paper eq. 2-8), the
/// cutoff, neighbour caching and the dynamics (paper eq. 9-11).
/// Every quantity is in the scene's own units (SceneUnits below): lengths
/// marked "(r0)" in the natural spacing r0, energies in epsilon, time in
/// tau = r0 sqrt(mass / epsilon). A scene scaled by any factor (positions, r0,
/// solid sizes) therefore steps exactly as the original does, up to scale.

#include <Eigen/Core>
#include <cmath>
#include <string>
#include <vector>

namespace surfel::model {

enum class SpacingKind { LennardJones, Morse };
enum class IntegratorKind { ExplicitEuler, SymplecticEuler, VelocityVerlet, RK4, ImplicitEuler };
/// Every integrator, in the order menus and benchmarks list them.
inline constexpr IntegratorKind kIntegrators[] = {IntegratorKind::ExplicitEuler, IntegratorKind::SymplecticEuler,
                                                  IntegratorKind::VelocityVerlet, IntegratorKind::RK4,
                                                  IntegratorKind::ImplicitEuler};

const char* toString(SpacingKind k);
const char* toString(IntegratorKind k);
bool parseSpacingKind(const std::string& s, SpacingKind& out);
bool parseIntegratorKind(const std::string& s, IntegratorKind& out);

/// The stretching rule (note 7.1): fills openings between neighbours.
struct StretchRule {
    double dMin = 2.0;      ///< (r0) pairs at least this far apart ...
    double dMax = 2.5;      ///< (r0) ... and at most this far get a midpoint candidate
    double rEmpty = 1.0;    ///< (r0) kept when nothing lies this close to it
    double minNormalCos = std::cos(0.785398);   ///< the pair's normals within 45 degrees
    double maxChordCos = 0.5;                   ///< |n_i . r^| below this: one sheet
    bool operator==(const StretchRule&) const = default;
};

/// The growing rule (note 7.2): fills angular gaps in a particle's tangent plane.
struct GrowRule {
    int nMin = 0, nMax = 6;          ///< immediate-neighbour count in [nMin, nMax)
    double thetaMin = 100;           ///< degrees; gaps of at least this ...
    double thetaMax = 360;           ///< ... and at most this get particles
    double immediate = 1.5;          ///< (r0) radius of the immediate neighbours
    double rEmpty = 0.8;             ///< (r0)
    bool operator==(const GrowRule&) const = default;
};

/// Curvature-adaptive spacing (the paper's future work; adaptive_spacing.h):
/// each particle's r0 follows the local curvature within [minScale, maxScale]
/// r0, so flat regions carry fewer particles for the same geometric error.
struct SpacingRule {
    double minScale = 0.5, maxScale = 2.0;   ///< bounds of a particle's spacing factor
    double tolerance = 0.02;   ///< (r0) target deviation of a chord from the surface, kappa h^2 / 8
    double grading = 0.3;      ///< largest change of the factor per r0 of distance
    double rate = 0.5;         ///< fraction of the way to the target taken per update
    int every = 10;            ///< steps between updates (and creation and removal passes)
    double crowd = 0.7;        ///< a neighbour closer than this (local r0) is removed (the younger)
    /// Growth while adapting fills angular gaps of at least this (degrees).
    /// The sheet rule's 100 churns on a closed surface: measured on the
    /// rounded disc at spacing 0.5, 5,587 particles created and 5,562 removed
    /// in 1,000 steps, against 96 and 0 at 130.
    double growGap = 130;
    bool operator==(const SpacingRule&) const = default;
};

/// The units a scene's parameters are stated in. Forces are then in
/// energy / length, torques in energy, speeds in length / time.
struct SceneUnits {
    double length = 1;   ///< r0
    double energy = 1;   ///< epsilon
    double mass = 1;     ///< Params::mass
    double time = 1;     ///< tau = r0 sqrt(mass / epsilon): the period scale of a bond
    double inertia() const { return mass * length * length; }
    double speed() const { return length / time; }
    double acceleration() const { return length / (time * time); }
};

struct Params {
    // spacing potential (paper eq. 2, note 2.1)
    SpacingKind spacing = SpacingKind::LennardJones;
    double r0 = 1.0;           ///< natural spacing: minimum of the spacing potential
    double epsilon = 1.0;      ///< well depth
    int ljN = 12, ljM = 6;     ///< LJ exponents n > m
    double morseAlpha = 6.0;   ///< Morse stiffness alpha * r0 (6 matches 12-6 curvature)
    double ljCap = 0.8;        ///< (r0) LJ continued linearly below this distance

    // weights of eq. 8, each in epsilon: the planarity and co-circularity
    // terms are taken of r / r0, so that the weights mean the same at any r0
    double alphaLJ = 1.0, alphaP = 1.0, alphaN = 1.0, alphaC = 0.0;

    // weighting function psi (eq. 7)
    double psiK = 1.0;
    double psiA = 1.0;         ///< (r0) in-plane width a
    double psiB = 0.5;         ///< (r0) normal width b < a
    bool anisotropic = true;   ///< false: psi = K exp(-rho^2 / 2a^2)

    // range: C1 taper S on [cutoffStart, cutoff] multiplies each pair energy
    double cutoff = 2.5;       ///< (r0)
    double cutoffStart = 2.0;  ///< (r0)
    double orientCutoff = 0;   ///< (r0) orientation terms taper to 0 over [0.8, 1] of this; 0 = at the cutoff
    double skin = 0.3;         ///< (r0) Verlet skin; lists rebuilt after skin/2 motion
    /// Pairs evaluated in float from the double difference of positions and
    /// summed in double; positions, integration and everything else stay
    /// double (bench_integrators measures what it costs and gains).
    bool floatKernel = false;

    // dynamics
    IntegratorKind integrator = IntegratorKind::SymplecticEuler;
    double dt = 0.01;          ///< (tau)
    bool adaptiveDt = false;   ///< the editor's solver follows the estimated stability limit (GuardedStepper)
    double dampingV = 2.0;     ///< beta_v (mass / tau)
    double dampingW = 0.5;     ///< beta_omega (mass r0^2 / tau)
    double mass = 1.0;         ///< default mass of new particles, and the unit of mass
    double inertia = 0.1;      ///< default scalar inertia of new particles (mass r0^2)
    Eigen::Vector3d gravity = Eigen::Vector3d::Zero();   ///< (r0 / tau^2)
    double maxStep = 0.1;      ///< (r0) largest displacement in one step
    int threads = 0;           ///< 0: OMP_NUM_THREADS, else every core the process may use

    // particle creation during the run (paper section 7): every N steps, 0 = off
    int stretchEvery = 0;
    int growEvery = 0;
    int crowdEvery = 0;        ///< removal of particles closer than crowdFraction r0
    double crowdFraction = 0.5;
    StretchRule stretchRule;
    GrowRule growRule;

    // heat (note 6.4-6.5): per-particle temperature, raised by tools
    bool heatGating = false;   ///< cold particles (heat < coldBelow) are frozen and do not spawn
    double coldBelow = 0.05;
    double heatDecay = 0;      ///< (tau) time constant of the decay towards 0; 0 = heat stays
    double meltFrom = 1.0;     ///< bonds weaken above this heat ...
    double meltFull = 1.5;     ///< ... and are gone at this heat

    // curvature-adaptive spacing: off, every particle's r0 is r0
    bool adaptiveSpacing = false;
    SpacingRule spacingRule;

    // sleeping: particles at rest are skipped until something near them moves
    bool sleeping = false;
    double sleepSpeed = 1e-4;  ///< (r0 / tau) slower than this, and ...
    double sleepForce = 1e-3;  ///< ... a net force below this (epsilon / r0) and torque below this (epsilon), ...
    int sleepSteps = 64;       ///< ... for this many steps, with the speed not growing: asleep
    double wakeSpeed = 2e-4;   ///< (r0 / tau) a neighbour this fast wakes a sleeper

    /// Reasons the parameters are unusable; empty when valid.
    std::vector<std::string> problems() const;
    /// Every field equal (an edit that changes nothing is no edit).
    bool operator==(const Params&) const = default;

    /// The units of these parameters (all 1 at the defaults, so a default
    /// scene's numbers are the same in any units).
    SceneUnits units() const { return {r0, epsilon, mass, r0 * std::sqrt(mass / epsilon)}; }
    double cutoffAbs() const { return cutoff * r0; }
    double listRadius() const { return (cutoff + skin) * r0; }
};

}  // namespace surfel::model
