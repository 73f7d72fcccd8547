#version 330 core
in vec3 direction;
layout (location = 0) out vec4 fragcolor;

uniform samplerCube skybox;

void main()
{
    fragcolor = vec4(texture(skybox, direction).rgb, 1.0);
}
