// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// One OpenGL 3.3 core renderer for every display of a particle surface:
/// points, axes (local frames), discs (oriented splats), wireframe, flat and
/// smooth shading (paper Figure 4), coloured by heat, selection and flags.
/// It holds no context: a host (OSMesa headless, QOpenGLWidget in the
/// editor) makes one current and passes its get-proc-address function.
/// Buffers are reused and updated in place from frame to frame.

#include "gl_functions.h"
#include "model/particles.h"
#include "model/solids.h"
#include "model/triangulate.h"
#include "views/camera.h"

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

namespace surfel::render {

enum class RenderMode { Points, Axes, Discs, Wireframe, Flat, Smooth };
const char* toString(RenderMode m);
bool parseRenderMode(const std::string& s, RenderMode& out);
bool needsMesh(RenderMode m);

/// What to draw: views of the caller's arrays (a snapshot's).
struct RenderScene {
    const std::vector<Eigen::Vector3d>* positions = nullptr;
    const std::vector<Eigen::Quaterniond>* frames = nullptr;
    const std::vector<std::uint8_t>* flags = nullptr;    ///< optional
    const std::vector<float>* heat = nullptr;            ///< optional, 0..1
    const std::vector<char>* selected = nullptr;         ///< optional
    const model::Mesh* mesh = nullptr;                   ///< for the mesh modes
    /// Solids drawn as outlines over every mode, each in its colours[0].
    const std::vector<model::Mesh>* solids = nullptr;
    double r0 = 1;
};

/// A scene of a world's particles; `heat` receives the heat as floats and
/// must outlive the scene.
RenderScene sceneOf(const model::ParticleSet& s, double r0, const model::Mesh* mesh, std::vector<float>& heat);

/// Outline meshes of solids, coloured by role (inactive ones grey).
std::vector<model::Mesh> solidOutlines(const std::vector<model::Solid>& solids, double r0);

/// Colour of a particle (linear RGB in 0..1) from its state.
Eigen::Vector3f particleColour(std::uint8_t flags, float heat, bool selected);

class Renderer {
public:
    ~Renderer();
    /// Loads GL and compiles the shaders; false with a reason on failure.
    bool initialize(GetProcAddress getProc, void* user, std::string* error);
    bool initialized() const { return m_ready; }
    void draw(const RenderScene& scene, const views::Camera& camera, RenderMode mode);
    /// Frees GL objects; call with the context current.
    void release();
    const GlFunctions& gl() const { return m_gl; }
    /// At most this many particles a draw call (0: as many as the GL allows),
    /// for tests of drawing a large set a part at a time.
    void setParticlesPerDrawCap(int cap) { m_particlesPerDrawCap = cap; }

private:
    unsigned compile(const char* vertex, const char* fragment, std::string* error);
    void drawParticles(const RenderScene& s, RenderMode mode);
    void drawMesh(const RenderScene& s, RenderMode mode);
    void drawSolids(const RenderScene& s);
    void upload(unsigned buffer, std::size_t& capacity, const void* data, std::size_t bytes, unsigned target);

    GlFunctions m_gl;
    bool m_ready = false;
    unsigned m_particleProgram = 0, m_meshProgram = 0;
    unsigned m_particleVao = 0, m_particleBuffer = 0, m_particleTexture = 0;
    int m_maxParticlesPerDraw = 1, m_particlesPerDrawCap = 0;
    unsigned m_meshVao = 0, m_meshVbo = 0, m_meshEbo = 0;
    std::size_t m_particleCapacity = 0, m_meshCapacity = 0, m_indexCapacity = 0;
    std::vector<float> m_particleData, m_meshVertices;
    std::vector<unsigned> m_indices;
    float m_view[16], m_proj[16];
};

}  // namespace surfel::render
