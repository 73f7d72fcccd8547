#version 330 core
// Plain textured mesh (props and tests): world-space transform, UVs passed through.
layout (location = 0) in vec3 VertexPosition;
layout (location = 1) in vec2 VertexTexCoord;

out vec2 texCoord;

uniform mat4 model;
uniform mat4 view;
uniform mat4 projection;

void main()
{
    texCoord = VertexTexCoord;
    gl_Position = projection * view * model * vec4(VertexPosition, 1.0);
}
