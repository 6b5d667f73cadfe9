// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// The editor's jobs on files and point sets: exporting the surface as a mesh
/// and fitting a surface to imported points, both in the background with a
/// progress dialog and Cancel, and importing points and solids. It holds the
/// imported point set between Import Points and Fit to Points.

#include "app/document.h"

#include <QObject>
#include <QString>
#include <atomic>
#include <functional>
#include <memory>
#include <vector>

class QWidget;

namespace surfel::model {
struct FitResult;
}

namespace surfel::app {

class Jobs : public QObject {
    Q_OBJECT
public:
    /// What the jobs need of the window.
    struct Host {
        /// The open document when a job starts or finishes (it may have been
        /// replaced while a job ran in the background).
        std::function<Document*()> document;
        /// The parent of the file and progress dialogs.
        QWidget* window = nullptr;
        /// A note in the status bar for `ms` milliseconds.
        std::function<void(const QString& message, int ms)> message;
        /// An error the user must see.
        std::function<void(const QString& message)> error;
    };
    explicit Jobs(Host host, QObject* parent = nullptr);

    /// File > Export Mesh: asks for the file, then exports to it.
    void exportMesh();
    /// Exports the current scene in the background (File > Export Mesh without the dialog).
    void exportMeshTo(const QString& path);
    /// Cancels a running export before its write begins.
    void cancelExport() {
        if (m_cancelExport) *m_cancelExport = true;
    }

    /// File > Import Points: asks for the file, then imports it.
    void importPoints();
    /// File > Import Points without the dialog: the points appear as fixed
    /// markers (an undoable step) and become the input of Fit; false on error.
    bool importPointsFrom(const QString& path);
    /// Fits a surface to the imported points in the background, with a
    /// progress dialog and Cancel; the result replaces the markers in one
    /// undoable step (Surface > Fit to Points).
    void fitPoints();
    /// Cancels a running fit; the world stays as it was.
    void cancelFit() {
        if (m_cancelFit) *m_cancelFit = true;
    }

    /// File > Import Solid: a closed mesh becomes a shaper solid.
    void importSolid();

signals:
    /// After a background export: empty on success, "cancelled", or the error.
    void exportFinished(const QString& error);
    /// After a fit: empty on success, "cancelled", or the error.
    void fitFinished(const QString& error);

private:
    /// Whether any marker of the imported points is still in `now`.
    bool markersShown(const model::World& now) const;
    void fitDone(const QString& error, const model::FitResult& result, bool alone);

    Host m_host;
    std::shared_ptr<std::atomic<bool>> m_cancelExport, m_cancelFit;
    // the imported point set: its samples and the marker particles showing them
    std::vector<model::Vec3> m_points;
    std::vector<model::ParticleId> m_pointMarkers;
    QString m_pointsPath;
};

}  // namespace surfel::app
