// SPDX-License-Identifier: GPL-3.0-or-later
#include "view_state.h"

namespace surfel::views {

void ViewState::setSource(SceneView::SnapshotSource s) {
    source = std::move(s);
    snapshot.reset();
    selected.clear();
    solidOutlines.clear();
}

bool ViewState::poll() {
    if (!source) return false;
    model::SnapshotPtr s = source();
    if (!s || (snapshot && s->revision == snapshot->revision)) return false;
    const bool first = !snapshot;
    snapshot = std::move(s);
    updateSelectionMask();
    solidOutlines = render::solidOutlines(snapshot->solids, snapshot->params.r0);
    if (first) frameAll();
    return true;
}

void ViewState::frameAll() {
    if (!snapshot || snapshot->p.empty()) return;
    Vec3 lo = snapshot->p[0], hi = lo;
    for (const Vec3& p : snapshot->p) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
    }
    camera.frame(lo, hi);
}

void ViewState::updateSelectionMask() {
    if (!snapshot) return;
    selected.assign(snapshot->size(), 0);
    if (selectedIds.empty()) return;
    for (int i = 0; i < snapshot->size(); ++i) selected[i] = selectedIds.count(snapshot->id[i]) ? 1 : 0;
}

render::RenderScene ViewState::scene(const model::Mesh* mesh) const {
    render::RenderScene sc;
    if (!snapshot) return sc;
    sc.positions = &snapshot->p;
    sc.frames = &snapshot->q;
    sc.flags = &snapshot->flags;
    sc.heat = &snapshot->heat;
    sc.selected = &selected;
    sc.mesh = mesh;
    sc.solids = &solidOutlines;
    sc.r0 = snapshot->params.r0;
    return sc;
}

}  // namespace surfel::views
