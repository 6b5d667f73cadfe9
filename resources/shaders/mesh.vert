#version 330 core
// The triangulated surface: wireframe, flat and smooth shading (Figure 4c/d).
layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aNormal;
layout(location = 2) in vec3 aColour;

uniform mat4 uView;
uniform mat4 uProj;

out vec3 vViewPos;
out vec3 vNormal;
out vec3 vColour;

void main() {
    vec4 v = uView * vec4(aPosition, 1.0);
    vViewPos = v.xyz;
    vNormal = mat3(uView) * aNormal;
    vColour = aColour;
    gl_Position = uProj * v;
}
