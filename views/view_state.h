// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// State shared by both view hosts: the snapshot source and the newest
/// snapshot seen, camera, mode and selection mask.

#include "views/scene_view.h"

namespace surfel::views {

struct ViewState {
    SceneView::SnapshotSource source;
    model::SnapshotPtr snapshot;
    Camera camera;
    render::RenderMode mode = render::RenderMode::Smooth;
    std::set<model::ParticleId> selectedIds;
    std::vector<char> selected;   ///< per index of `snapshot`
    std::vector<model::Mesh> solidOutlines;   ///< of `snapshot`'s solids

    /// A new source: the old one's snapshot goes (the new one's revisions
    /// may equal it) and the next poll takes the new one's.
    void setSource(SceneView::SnapshotSource s);
    /// Takes a newer snapshot from the source; true when there was one.
    bool poll();
    void frameAll();
    void updateSelectionMask();
    render::RenderScene scene(const model::Mesh* mesh) const;
};

}  // namespace surfel::views
