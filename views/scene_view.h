// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// What the editor needs of a 3-D view, whichever host draws it: the live
/// OpenGL widget (ParticleView) or the software view (SoftwareView, OSMesa
/// images, for platforms without GL such as the offscreen one).

#include "model/snapshot.h"
#include "views/camera.h"
#include "views/render/renderer.h"

#include <QWidget>
#include <functional>
#include <set>

namespace surfel::views {

class SceneView {
public:
    using SnapshotSource = std::function<model::SnapshotPtr()>;
    virtual ~SceneView() = default;
    virtual QWidget* widget() = 0;
    virtual void setSource(SnapshotSource source) = 0;
    virtual model::SnapshotPtr currentSnapshot() const = 0;
    virtual Camera& camera() = 0;
    virtual void setMode(render::RenderMode mode) = 0;
    virtual render::RenderMode mode() const = 0;
    virtual void setSelection(const std::set<model::ParticleId>& ids) = 0;
    virtual void frameAll() = 0;
    virtual void refresh() = 0;
    /// Milliseconds the last frame took to draw.
    virtual double frameMs() const = 0;
};

/// The best view this platform supports: ParticleView when OpenGL 3.3 is
/// available, else SoftwareView.
SceneView* createSceneView(QWidget* parent);

}  // namespace surfel::views
