#version 330 core
in vec3 vColour;
in vec3 vNormalView;
uniform int uShade;   // 1: light discs by their normal
out vec4 fragColour;

void main() {
    float light = 1.0;
    if (uShade == 1) light = 0.3 + 0.7 * abs(normalize(vNormalView).z);
    fragColour = vec4(vColour * light, 1.0);
}
