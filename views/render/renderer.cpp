// SPDX-License-Identifier: GPL-3.0-or-later
#include "renderer.h"

#include "shaders.inc"   // generated from resources/shaders by CMake

#include <algorithm>
#include <cmath>
#include <numbers>

namespace surfel::render {

namespace {

constexpr const char* kModeNames[] = {"points", "axes", "discs", "wireframe", "flat", "smooth"};
enum Icon { PointIcon, AxesIcon, DiscIcon };
constexpr int kParticleFloats = 12;   // three texels: (position, 0), quaternion, (colour, 0)
constexpr int kMeshFloats = 9;        // position 3, normal 3, colour 3
constexpr float kBackground[3] = {0.13f, 0.14f, 0.16f};

void toFloats(const Eigen::Matrix4d& m, float* out) {
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) out[4 * c + r] = float(m(r, c));   // column-major
}

/// Icon corners in the particle frame (units of r0): position and colour.
/// A disc's triangle has the disc of radius 1/2 for its inscribed circle.
std::vector<float> iconGeometry(Icon icon) {
    std::vector<float> v;
    auto add = [&](float x, float y, float z, float r, float g, float b) {
        for (float f : {x, y, z, r, g, b}) v.push_back(f);   // (insert trips a GCC 12 false warning)
    };
    if (icon == PointIcon) add(0, 0, 0, 1, 1, 1);
    if (icon == AxesIcon) {
        const float s = 0.45f;
        add(0, 0, 0, 1, 0.2f, 0.2f), add(s, 0, 0, 1, 0.2f, 0.2f);
        add(0, 0, 0, 0.2f, 0.9f, 0.2f), add(0, s, 0, 0.2f, 0.9f, 0.2f);
        add(0, 0, 0, 0.3f, 0.4f, 1), add(0, 0, s, 0.3f, 0.4f, 1);
    }
    if (icon == DiscIcon) {
        for (int k = 0; k < 3; ++k) {
            const double a = 2 * std::numbers::pi * k / 3 + std::numbers::pi / 2;
            add(float(std::cos(a)), float(std::sin(a)), 0, 1, 1, 1);
        }
    }
    return v;
}

}  // namespace

const char* toString(RenderMode m) { return kModeNames[int(m)]; }

bool parseRenderMode(const std::string& s, RenderMode& out) {
    for (int k = 0; k < 6; ++k)
        if (s == kModeNames[k]) {
            out = RenderMode(k);
            return true;
        }
    return false;
}

bool needsMesh(RenderMode m) { return m == RenderMode::Wireframe || m == RenderMode::Flat || m == RenderMode::Smooth; }

RenderScene sceneOf(const model::ParticleSet& s, double r0, const model::Mesh* mesh, std::vector<float>& heat) {
    heat.assign(s.heat.begin(), s.heat.end());
    RenderScene scene;
    scene.positions = &s.p;
    scene.frames = &s.q;
    scene.flags = &s.flags;
    scene.heat = &heat;
    scene.mesh = mesh;
    scene.r0 = r0;
    return scene;
}

std::vector<model::Mesh> solidOutlines(const std::vector<model::Solid>& solids, double r0) {
    std::vector<model::Mesh> out;
    for (const model::Solid& so : solids) {
        model::Mesh m = model::solidMesh(so, 6 * r0);
        Eigen::Vector3f c(0.6f, 0.6f, 0.6f);
        if (so.active) switch (so.role) {
            case model::SolidRole::Shaper: c = {0.3f, 0.85f, 0.4f}; break;      // green
            case model::SolidRole::Attractor: c = {0.75f, 0.4f, 0.95f}; break;  // violet
            case model::SolidRole::Mover: c = {0.2f, 0.8f, 0.9f}; break;        // cyan
            case model::SolidRole::Eraser: c = {0.95f, 0.3f, 0.3f}; break;      // red
            }
        if (so.active && so.heat > 0) c = {1.0f, 0.5f, 0.1f};                   // hot tools: orange
        m.colours.assign(m.vertices.size(), c);
        out.push_back(std::move(m));
    }
    return out;
}

Eigen::Vector3f particleColour(std::uint8_t flags, float heat, bool selected) {
    if (selected) return {1.0f, 0.85f, 0.1f};
    Eigen::Vector3f c(0.45f, 0.65f, 0.9f);                      // surface blue
    if (flags & 2) c = {0.95f, 0.55f, 0.15f};                    // unoriented (crease): orange
    if (flags & 1) c = {0.35f, 0.35f, 0.38f};                    // fixed: dark grey
    const float h = std::clamp(heat, 0.0f, 1.0f);
    c = (1 - h) * c + h * Eigen::Vector3f(0.95f, 0.15f, 0.1f);   // hot: red
    if (flags & 4) c *= 0.6f;                                    // asleep: dimmed
    return c;
}

Renderer::~Renderer() = default;   // GL objects need a current context: see release()

bool Renderer::initialize(GetProcAddress getProc, void* user, std::string* error) {
    std::string missing;
    if (!m_gl.load(getProc, user, &missing)) {
        if (error) *error = "OpenGL entry point " + missing + " is not available";
        return false;
    }
    m_particleProgram = compile(shaders::kParticlesVert, shaders::kParticlesFrag, error);
    m_meshProgram = compile(shaders::kMeshVert, shaders::kMeshFrag, error);
    if (!m_particleProgram || !m_meshProgram) return false;

    // the particles' buffer texture, and an empty vertex array: the particle
    // shader reads nothing but gl_VertexID and the texture
    m_gl.GenBuffers(1, &m_particleBuffer);
    m_gl.GenTextures(1, &m_particleTexture);
    m_gl.GenVertexArrays(1, &m_particleVao);
    GLint texels = 0;
    m_gl.GetIntegerv(GL_MAX_TEXTURE_BUFFER_SIZE, &texels);
    m_maxParticlesPerDraw = std::max(1, int(texels) / 3);
    m_gl.GenVertexArrays(1, &m_meshVao);
    m_gl.GenBuffers(1, &m_meshVbo);
    m_gl.GenBuffers(1, &m_meshEbo);
    m_gl.BindVertexArray(m_meshVao);
    m_gl.BindBuffer(GL_ARRAY_BUFFER, m_meshVbo);
    m_gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, m_meshEbo);
    const GLsizei stride = kMeshFloats * sizeof(float);
    for (int a = 0; a < 3; ++a) {
        m_gl.VertexAttribPointer(a, 3, GL_FLOAT, GL_FALSE, stride, (void*)(3 * a * sizeof(float)));
        m_gl.EnableVertexAttribArray(a);
    }
    m_gl.BindVertexArray(0);
    m_ready = true;
    return true;
}

unsigned Renderer::compile(const char* vertex, const char* fragment, std::string* error) {
    auto stage = [&](GLenum type, const char* src) -> unsigned {
        const unsigned s = m_gl.CreateShader(type);
        m_gl.ShaderSource(s, 1, &src, nullptr);
        m_gl.CompileShader(s);
        GLint ok = 0;
        m_gl.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
        if (!ok) {
            char log[2048] = {};
            m_gl.GetShaderInfoLog(s, sizeof log, nullptr, log);
            if (error) *error = std::string("shader compilation failed: ") + log;
            m_gl.DeleteShader(s);
            return 0;
        }
        return s;
    };
    const unsigned vs = stage(GL_VERTEX_SHADER, vertex), fs = vs ? stage(GL_FRAGMENT_SHADER, fragment) : 0;
    if (!vs || !fs) return 0;
    const unsigned p = m_gl.CreateProgram();
    m_gl.AttachShader(p, vs);
    m_gl.AttachShader(p, fs);
    m_gl.LinkProgram(p);
    m_gl.DeleteShader(vs);
    m_gl.DeleteShader(fs);
    GLint ok = 0;
    m_gl.GetProgramiv(p, GL_LINK_STATUS, &ok);
    if (!ok) {
        char log[2048] = {};
        m_gl.GetProgramInfoLog(p, sizeof log, nullptr, log);
        if (error) *error = std::string("shader link failed: ") + log;
        m_gl.DeleteProgram(p);
        return 0;
    }
    return p;
}

void Renderer::upload(unsigned buffer, std::size_t& capacity, const void* data, std::size_t bytes, unsigned target) {
    m_gl.BindBuffer(target, buffer);
    if (bytes > capacity) {   // grow with headroom, then update in place
        capacity = bytes + bytes / 2;
        m_gl.BufferData(target, GLsizeiptr(capacity), nullptr, GL_DYNAMIC_DRAW);
    }
    if (bytes) m_gl.BufferSubData(target, 0, GLsizeiptr(bytes), data);
}

void Renderer::draw(const RenderScene& scene, const views::Camera& camera, RenderMode mode) {
    if (!m_ready) return;
    m_gl.Viewport(0, 0, camera.width, camera.height);
    m_gl.ClearColor(kBackground[0], kBackground[1], kBackground[2], 1.0f);
    m_gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    m_gl.Enable(GL_DEPTH_TEST);
    m_gl.DepthFunc(GL_LESS);
    toFloats(camera.view(), m_view);
    toFloats(camera.projection(), m_proj);
    if (needsMesh(mode)) drawMesh(scene, mode);
    else drawParticles(scene, mode);
    drawSolids(scene);
    m_gl.BindVertexArray(0);
}

void Renderer::drawParticles(const RenderScene& s, RenderMode mode) {
    const int n = s.positions ? int(s.positions->size()) : 0;
    if (n == 0 || !s.frames || int(s.frames->size()) != n) return;
    m_particleData.resize(std::size_t(n) * kParticleFloats);
    for (int i = 0; i < n; ++i) {
        const Eigen::Vector3d& p = (*s.positions)[i];
        const Eigen::Quaterniond& q = (*s.frames)[i];
        const Eigen::Vector3f c = particleColour(s.flags ? (*s.flags)[i] : 0, s.heat ? (*s.heat)[i] : 0.0f,
                                                 s.selected && i < int(s.selected->size()) && (*s.selected)[i]);
        const float values[kParticleFloats] = {float(p.x()), float(p.y()), float(p.z()), 0.0f,
                                               float(q.x()), float(q.y()), float(q.z()), float(q.w()),
                                               c.x(),        c.y(),        c.z(),        0.0f};
        std::copy(values, values + kParticleFloats, &m_particleData[std::size_t(i) * kParticleFloats]);
    }

    const Icon icon = mode == RenderMode::Points ? PointIcon : mode == RenderMode::Axes ? AxesIcon : DiscIcon;
    const std::vector<float> geo = iconGeometry(icon);
    const int corners = int(geo.size() / 6);
    float corner[18] = {}, cornerColour[18] = {};
    for (int k = 0; k < corners; ++k)
        for (int d = 0; d < 3; ++d) corner[3 * k + d] = geo[6 * k + d], cornerColour[3 * k + d] = geo[6 * k + 3 + d];

    const unsigned prog = m_particleProgram;
    m_gl.UseProgram(prog);
    m_gl.UniformMatrix4fv(m_gl.GetUniformLocation(prog, "uView"), 1, GL_FALSE, m_view);
    m_gl.UniformMatrix4fv(m_gl.GetUniformLocation(prog, "uProj"), 1, GL_FALSE, m_proj);
    m_gl.Uniform1f(m_gl.GetUniformLocation(prog, "uScale"), float(s.r0));
    m_gl.Uniform1f(m_gl.GetUniformLocation(prog, "uPointSize"), 5.0f);
    m_gl.Uniform1i(m_gl.GetUniformLocation(prog, "uCorners"), corners);
    m_gl.Uniform3fv(m_gl.GetUniformLocation(prog, "uCorner"), corners, corner);
    m_gl.Uniform3fv(m_gl.GetUniformLocation(prog, "uCornerColour"), corners, cornerColour);
    m_gl.Uniform1i(m_gl.GetUniformLocation(prog, "uUseLocalColour"), icon == AxesIcon);
    m_gl.Uniform1i(m_gl.GetUniformLocation(prog, "uShade"), icon == DiscIcon);
    m_gl.Uniform1i(m_gl.GetUniformLocation(prog, "uRound"), icon == DiscIcon);
    m_gl.Uniform1i(m_gl.GetUniformLocation(prog, "uParticles"), 0);
    m_gl.ActiveTexture(GL_TEXTURE0);
    m_gl.BindTexture(GL_TEXTURE_BUFFER, m_particleTexture);
    if (icon == PointIcon) m_gl.Enable(GL_PROGRAM_POINT_SIZE);
    m_gl.BindVertexArray(m_particleVao);
    const GLenum prim = icon == PointIcon ? GL_POINTS : icon == AxesIcon ? GL_LINES : GL_TRIANGLES;
    // a buffer texture may hold as few as 65,536 texels (the GL 3.3 minimum):
    // more particles than that are drawn a part at a time from the buffer's start
    const int perDraw = std::min(m_maxParticlesPerDraw, m_particlesPerDrawCap > 0 ? m_particlesPerDrawCap : n);
    for (int first = 0; first < n; first += perDraw) {
        const int count = std::min(perDraw, n - first);
        upload(m_particleBuffer, m_particleCapacity, &m_particleData[std::size_t(first) * kParticleFloats],
               std::size_t(count) * kParticleFloats * sizeof(float), GL_TEXTURE_BUFFER);
        m_gl.TexBuffer(GL_TEXTURE_BUFFER, GL_RGBA32F, m_particleBuffer);
        m_gl.DrawArrays(prim, 0, count * corners);
    }
    m_gl.BindTexture(GL_TEXTURE_BUFFER, 0);   // no buffer texture left bound for the host's own drawing
}

void Renderer::drawMesh(const RenderScene& s, RenderMode mode) {
    if (!s.mesh || s.mesh->faces.empty()) return;
    const model::Mesh& m = *s.mesh;
    const int nv = int(m.vertices.size());
    // vertex normals: the particle normal where it agrees with the faces,
    // else the area-weighted face normal (unoriented particles)
    std::vector<Eigen::Vector3d> faceSum(nv, Eigen::Vector3d::Zero());
    for (const model::Face& f : m.faces) {
        const Eigen::Vector3d cr = (m.vertices[f[1]] - m.vertices[f[0]]).cross(m.vertices[f[2]] - m.vertices[f[0]]);
        for (int v : f) faceSum[v] += cr;
    }
    m_meshVertices.resize(std::size_t(nv) * kMeshFloats);
    for (int v = 0; v < nv; ++v) {
        Eigen::Vector3d n = faceSum[v];
        if (v < int(m.normals.size()) && m.normals[v].dot(n) > 0) n = m.normals[v];
        n = n.squaredNorm() > 0 ? n.normalized() : Eigen::Vector3d::UnitZ();
        const Eigen::Vector3f c =
            particleColour(s.flags && v < int(s.flags->size()) ? (*s.flags)[v] : 0,
                           s.heat && v < int(s.heat->size()) ? (*s.heat)[v] : 0.0f,
                           s.selected && v < int(s.selected->size()) && (*s.selected)[v]);
        const Eigen::Vector3d& p = m.vertices[v];
        const float values[kMeshFloats] = {float(p.x()), float(p.y()), float(p.z()), float(n.x()), float(n.y()),
                                           float(n.z()), c.x(), c.y(), c.z()};
        std::copy(values, values + kMeshFloats, &m_meshVertices[std::size_t(v) * kMeshFloats]);
    }
    m_indices.clear();
    for (const model::Face& f : m.faces)
        for (int c : f) m_indices.push_back(unsigned(c));
    m_gl.BindVertexArray(m_meshVao);
    upload(m_meshVbo, m_meshCapacity, m_meshVertices.data(), m_meshVertices.size() * sizeof(float), GL_ARRAY_BUFFER);
    upload(m_meshEbo, m_indexCapacity, m_indices.data(), m_indices.size() * sizeof(unsigned), GL_ELEMENT_ARRAY_BUFFER);

    const unsigned prog = m_meshProgram;
    m_gl.UseProgram(prog);
    m_gl.UniformMatrix4fv(m_gl.GetUniformLocation(prog, "uView"), 1, GL_FALSE, m_view);
    m_gl.UniformMatrix4fv(m_gl.GetUniformLocation(prog, "uProj"), 1, GL_FALSE, m_proj);
    m_gl.Uniform3f(m_gl.GetUniformLocation(prog, "uWireColour"), 0.85f, 0.9f, 0.95f);
    m_gl.Uniform3f(m_gl.GetUniformLocation(prog, "uBackground"), kBackground[0], kBackground[1], kBackground[2]);
    const int shaderMode = mode == RenderMode::Flat ? 0 : mode == RenderMode::Smooth ? 1 : 2;
    m_gl.Uniform1i(m_gl.GetUniformLocation(prog, "uMode"), shaderMode);
    if (mode == RenderMode::Wireframe) {
        // hidden lines: fill the faces in the background colour, pushed back
        // in depth, then draw the edges over them
        m_gl.Uniform1i(m_gl.GetUniformLocation(prog, "uMode"), 3);
        m_gl.Enable(GL_POLYGON_OFFSET_FILL);
        m_gl.PolygonOffset(1.0f, 1.0f);
        m_gl.DrawElements(GL_TRIANGLES, GLsizei(m_indices.size()), GL_UNSIGNED_INT, nullptr);
        m_gl.Disable(GL_POLYGON_OFFSET_FILL);
        m_gl.Uniform1i(m_gl.GetUniformLocation(prog, "uMode"), 2);
        m_gl.PolygonMode(GL_FRONT_AND_BACK, GL_LINE);
    }
    m_gl.DrawElements(GL_TRIANGLES, GLsizei(m_indices.size()), GL_UNSIGNED_INT, nullptr);
    m_gl.PolygonMode(GL_FRONT_AND_BACK, GL_FILL);
}

// Solids are tools, not the model: thin outlines that never hide the surface.
void Renderer::drawSolids(const RenderScene& s) {
    if (!s.solids || s.solids->empty()) return;
    const unsigned prog = m_meshProgram;
    m_gl.UseProgram(prog);
    m_gl.UniformMatrix4fv(m_gl.GetUniformLocation(prog, "uView"), 1, GL_FALSE, m_view);
    m_gl.UniformMatrix4fv(m_gl.GetUniformLocation(prog, "uProj"), 1, GL_FALSE, m_proj);
    m_gl.Uniform1i(m_gl.GetUniformLocation(prog, "uMode"), 2);
    m_gl.BindVertexArray(m_meshVao);
    m_gl.PolygonMode(GL_FRONT_AND_BACK, GL_LINE);
    for (const model::Mesh& m : *s.solids) {
        if (m.faces.empty()) continue;
        m_meshVertices.assign(m.vertices.size() * kMeshFloats, 0.0f);
        for (std::size_t v = 0; v < m.vertices.size(); ++v)
            for (int d = 0; d < 3; ++d) m_meshVertices[v * kMeshFloats + d] = float(m.vertices[v][d]);
        m_indices.clear();
        for (const model::Face& f : m.faces)
            for (int c : f) m_indices.push_back(unsigned(c));
        upload(m_meshVbo, m_meshCapacity, m_meshVertices.data(), m_meshVertices.size() * sizeof(float), GL_ARRAY_BUFFER);
        upload(m_meshEbo, m_indexCapacity, m_indices.data(), m_indices.size() * sizeof(unsigned), GL_ELEMENT_ARRAY_BUFFER);
        const Eigen::Vector3f c = m.colours.empty() ? Eigen::Vector3f(0.6f, 0.6f, 0.6f) : m.colours.front();
        m_gl.Uniform3f(m_gl.GetUniformLocation(prog, "uWireColour"), c.x(), c.y(), c.z());
        m_gl.DrawElements(GL_TRIANGLES, GLsizei(m_indices.size()), GL_UNSIGNED_INT, nullptr);
    }
    m_gl.PolygonMode(GL_FRONT_AND_BACK, GL_FILL);
}

void Renderer::release() {
    if (!m_ready) return;
    m_gl.DeleteProgram(m_particleProgram);
    m_gl.DeleteProgram(m_meshProgram);
    m_gl.DeleteTextures(1, &m_particleTexture);
    const unsigned arrays[2] = {m_particleVao, m_meshVao};
    m_gl.DeleteVertexArrays(2, arrays);
    const unsigned buffers[3] = {m_particleBuffer, m_meshVbo, m_meshEbo};
    m_gl.DeleteBuffers(3, buffers);
    m_ready = false;
}

}  // namespace surfel::render
