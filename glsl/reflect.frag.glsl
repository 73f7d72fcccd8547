#version 330 core
// Reflection effect, stage 2: the skybox seen along reflect(I, N), I from the camera to the
// fragment and N the surface normal, both in world space.
in vec3 worldPos;
in vec3 worldNormal;
layout (location = 0) out vec4 fragcolor;

uniform vec3 cameraPos;
uniform samplerCube skybox;

void main()
{
    vec3 I = normalize(worldPos - cameraPos);
    vec3 R = reflect(I, normalize(worldNormal));
    fragcolor = vec4(texture(skybox, R).rgb, 1.0);
}
