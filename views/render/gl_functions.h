// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// Every OpenGL entry point the renderer uses, resolved at run time through a
/// get-proc-address callback (OSMesaGetProcAddress headless,
/// QOpenGLContext::getProcAddress in the editor). The renderer never calls a
/// plain gl* symbol: under Qt those resolve to glvnd's libOpenGL, which draws
/// nothing into an OSMesa context.

#include <GL/glcorearb.h>
#include <string>

namespace surfel::render {

using GetProcAddress = void* (*)(const char* name, void* user);

#define SURFEL_GL_FUNCTIONS(X)                                                     \
    X(PFNGLGETSTRINGPROC, GetString)                                               \
    X(PFNGLGETERRORPROC, GetError)                                                 \
    X(PFNGLVIEWPORTPROC, Viewport)                                                 \
    X(PFNGLCLEARCOLORPROC, ClearColor)                                             \
    X(PFNGLCLEARPROC, Clear)                                                       \
    X(PFNGLENABLEPROC, Enable)                                                     \
    X(PFNGLDISABLEPROC, Disable)                                                   \
    X(PFNGLDEPTHFUNCPROC, DepthFunc)                                               \
    X(PFNGLPOLYGONMODEPROC, PolygonMode)                                           \
    X(PFNGLPOLYGONOFFSETPROC, PolygonOffset)                                       \
    X(PFNGLREADPIXELSPROC, ReadPixels)                                             \
    X(PFNGLFINISHPROC, Finish)                                                     \
    X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays)                                   \
    X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray)                                   \
    X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays)                             \
    X(PFNGLGENBUFFERSPROC, GenBuffers)                                             \
    X(PFNGLBINDBUFFERPROC, BindBuffer)                                             \
    X(PFNGLBUFFERDATAPROC, BufferData)                                             \
    X(PFNGLBUFFERSUBDATAPROC, BufferSubData)                                       \
    X(PFNGLDELETEBUFFERSPROC, DeleteBuffers)                                       \
    X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer)                           \
    X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray)                   \
    X(PFNGLCREATESHADERPROC, CreateShader)                                         \
    X(PFNGLSHADERSOURCEPROC, ShaderSource)                                         \
    X(PFNGLCOMPILESHADERPROC, CompileShader)                                       \
    X(PFNGLGETSHADERIVPROC, GetShaderiv)                                           \
    X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog)                                 \
    X(PFNGLDELETESHADERPROC, DeleteShader)                                         \
    X(PFNGLCREATEPROGRAMPROC, CreateProgram)                                       \
    X(PFNGLATTACHSHADERPROC, AttachShader)                                         \
    X(PFNGLLINKPROGRAMPROC, LinkProgram)                                           \
    X(PFNGLGETPROGRAMIVPROC, GetProgramiv)                                         \
    X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog)                               \
    X(PFNGLDELETEPROGRAMPROC, DeleteProgram)                                       \
    X(PFNGLUSEPROGRAMPROC, UseProgram)                                             \
    X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation)                             \
    X(PFNGLUNIFORMMATRIX4FVPROC, UniformMatrix4fv)                                 \
    X(PFNGLUNIFORM1FPROC, Uniform1f)                                               \
    X(PFNGLUNIFORM1IPROC, Uniform1i)                                               \
    X(PFNGLUNIFORM3FPROC, Uniform3f)                                               \
    X(PFNGLDRAWARRAYSPROC, DrawArrays)                                             \
    X(PFNGLGETINTEGERVPROC, GetIntegerv)                                           \
    X(PFNGLGENTEXTURESPROC, GenTextures)                                           \
    X(PFNGLBINDTEXTUREPROC, BindTexture)                                           \
    X(PFNGLDELETETEXTURESPROC, DeleteTextures)                                     \
    X(PFNGLACTIVETEXTUREPROC, ActiveTexture)                                       \
    X(PFNGLTEXBUFFERPROC, TexBuffer)                                               \
    X(PFNGLUNIFORM3FVPROC, Uniform3fv)                                             \
    X(PFNGLDRAWELEMENTSPROC, DrawElements)

/// The table; `load` fills it and names the first missing entry point.
struct GlFunctions {
#define SURFEL_GL_MEMBER(type, name) type name = nullptr;
    SURFEL_GL_FUNCTIONS(SURFEL_GL_MEMBER)
#undef SURFEL_GL_MEMBER
    bool load(GetProcAddress getProc, void* user, std::string* missing);
};

}  // namespace surfel::render
