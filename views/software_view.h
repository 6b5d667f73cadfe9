// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// The view for platforms without OpenGL (the offscreen platform of the GUI
/// tests, remote sessions): the same renderer on an OSMesa context, its image
/// painted as a pixmap. Slower than the live view but identical in content.

#include "views/scene_view.h"
#include "views/view_state.h"

#include <QImage>
#include <QTimer>

namespace surfel::views {

class SoftwareView : public QWidget, public SceneView {
    Q_OBJECT
public:
    explicit SoftwareView(QWidget* parent = nullptr);

    QWidget* widget() override { return this; }
    void setSource(SnapshotSource source) override;
    model::SnapshotPtr currentSnapshot() const override { return m_state.snapshot; }
    Camera& camera() override { return m_state.camera; }
    void setMode(render::RenderMode mode) override;
    render::RenderMode mode() const override { return m_state.mode; }
    void setSelection(const std::set<model::ParticleId>& ids) override;
    void frameAll() override;
    double frameMs() const override { return m_frameMs; }
    void refresh() override;

    /// The last image drawn (for tests and screenshots).
    const QImage& image() const { return m_image; }
    QString status() const { return m_status; }

protected:
    void paintEvent(QPaintEvent*) override;
    void resizeEvent(QResizeEvent*) override;

private:
    void poll();
    ViewState m_state;
    QImage m_image;
    QTimer m_timer;
    model::Mesh m_mesh;
    std::uint64_t m_meshRevision = 0;
    bool m_dirty = true;
    QString m_status;
    double m_frameMs = 0;
};

}  // namespace surfel::views
