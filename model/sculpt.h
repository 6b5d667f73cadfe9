// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// The model side of the shaping tools (paper sections 6.3-7): heating,
/// creasing, cutting with a hot knife, welding and pulling with a soft
/// falloff. Each is one edit of a World, so the editor's tools, timelines
/// and tests share them; none knows about views or pointers.

#include "world.h"

#include <vector>

namespace surfel::model {

/// Raises particles within `radius` of `centre` to at least `amount`; returns how many.
int heatRegion(World& w, const Vec3& centre, double radius, double amount);

/// Marks particles within `radius` of the segment ab unoriented (crease)
/// or oriented again (crease = false); returns how many changed.
int creaseAlong(World& w, const Vec3& a, const Vec3& b, double radius, bool crease = true);

/// A hot knife drawn from a to b, its blade containing the segment and the
/// view direction: particles within `halfWidth` of the blade (and within
/// `depth` of the segment along the view) are pushed out to its faces and
/// heated to `heat`; a pushed particle closer than 0.8 r0 to one kept is
/// removed, so each rim is one row at about the spacing, not the squeezed
/// band (which buckled back into the gap). With
/// 2 halfWidth beyond the cutoff the two sides no longer interact (note 6.4).
/// Returns how many particles were moved.
/// Adds the ids of the pushed particles that are left to `pushed` when
/// given. Particles within `slack` of a face stay where they are (a blade
/// passed again leaves what its rims' ties let drift a little).
int knifeCut(World& w, const Vec3& a, const Vec3& b, const Vec3& viewDir, double halfWidth, double depth,
             double heat, std::vector<ParticleId>* pushed = nullptr, double slack = 0);

/// One knife stroke: its blades so far. Each new blade also clears again
/// what crept back into the earlier ones, and the rims along every blade
/// are tied where they are (the world's tethers, kTieStiffness) until the
/// stroke lets them go. While a stroke is drawn its slit ends in a tip, where the
/// two rims are still in reach of each other; the tip pulls them together
/// and the slit zips shut behind a slow stroke (in the editor, where the
/// solver takes hundreds of steps between two pointer events, a stroke
/// across a sheet left it in one piece, crumpled). Cleared again but not
/// tied, the rims crept back between every two events and each blade pushed
/// and thinned them once more: at 2,000 steps an event a stroke at 40
/// degrees lost 105 particles where its blade covered 73, and one along an
/// edge of the default sheet buckled it 1.4 r0 out of its plane.
class KnifeStroke {
public:
    KnifeStroke(double halfWidth, double depth, double heat) : m_halfWidth(halfWidth), m_depth(depth), m_heat(heat) {}
    /// Cuts from a to b with a blade holding `normal` (knifeCut's `viewDir`),
    /// then along every earlier blade again. Returns how many particles moved.
    int cut(World& w, const Vec3& a, const Vec3& b, const Vec3& normal);
    /// (epsilon / r0^2), as the Stretch tool's ties.
    static constexpr double kTieStiffness = 200;
    /// (r0) How far into an earlier blade a particle must creep before that
    /// blade pushes it out again. Pushed again however little it had crept,
    /// a rim particle was thinned away now and then beside its neighbours on
    /// the face (a stroke at 40 degrees, 2,000 steps an event, lost 76
    /// where its blade covered 73).
    static constexpr double kCreep = 0.1;

    /// (r0) How far beyond the blade's faces its rims are tied: the row
    /// the thinning keeps next to each face (1.73 r0 from a row along the
    /// stroke, the pushed rows being thinned away).
    static constexpr double kRimWidth = 0.75;

private:
    struct Blade {
        Vec3 a, b, normal;
    };
    /// Ties the particles within kRimWidth beyond the faces of every blade
    /// where they are (and those `pushed` again where they were pushed to).
    void tieRims(World& w, const std::vector<ParticleId>& pushed) const;
    std::vector<Blade> m_blades;
    double m_halfWidth, m_depth, m_heat;
};

/// The particles connected to `seed` by neighbours closer than 1.5 r0.
std::vector<ParticleId> pieceOf(const World& w, ParticleId seed);

/// Moves particles rigidly by `delta` (velocities cleared). Here and in
/// pull and knifeCut a moved particle's spring moves with it (World::carrySprings).
void translate(World& w, const std::vector<ParticleId>& ids, const Vec3& delta);

/// How near (r0) a welded piece's particles may lie to the surface they are
/// welded to: nearer ones give way (weldSeam).
inline constexpr double kWeldGap = 0.9;

/// Prepares a weld of `piece` to whatever it now touches (note 6.3): when
/// most cross-seam neighbours face the other way the piece's frames are
/// flipped; where the piece overlaps the other surface, its particles
/// within kWeldGap r0 of that surface are removed (the surface stays, the
/// piece gives way), and particles closer than half r0 are merged.
/// Returns the number of particles flipped.
int weldSeam(World& w, const std::vector<ParticleId>& piece);

/// Moves particle `centre` by `delta` and its neighbours within `radius`
/// by delta (1 - (d/radius)^2)^2, d measured across the pull: a soft pull of the
/// surface. Their frames tilt with the slope the pull gives the surface.
/// Pinned particles stay, except the centre. Returns how many moved, and
/// adds each one's id and displacement to `moved` when given.
int pull(World& w, ParticleId centre, const Vec3& delta, double radius,
         std::vector<std::pair<ParticleId, Vec3>>* moved = nullptr);

}  // namespace surfel::model
