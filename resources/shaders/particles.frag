#version 330 core
in vec3 vColour;
in vec3 vNormalView;
in vec2 vLocal;
uniform int uShade;   // 1: light discs by their normal
uniform int uRound;   // 1: keep the disc of radius r0 / 2 inside the triangle
out vec4 fragColour;

void main() {
    if (uRound == 1 && dot(vLocal, vLocal) > 0.25) discard;
    float light = 1.0;
    if (uShade == 1) light = 0.3 + 0.7 * abs(normalize(vNormalView).z);
    fragColour = vec4(vColour * light, 1.0);
}
