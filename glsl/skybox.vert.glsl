#version 330 core
// Skybox: a unit cube around the camera. The view's translation is removed (mat3(view)) and
// z = w puts every fragment on the far plane, where depth test LEQUAL lets it through only
// where nothing else was drawn.
layout (location = 0) in vec3 VertexPosition;

out vec3 direction;

uniform mat4 view;
uniform mat4 projection;

void main()
{
    direction = VertexPosition;  // world-space direction, the cube map's lookup vector
    vec4 pos = projection * mat4(mat3(view)) * vec4(VertexPosition, 1.0);
    gl_Position = pos.xyww;
}
