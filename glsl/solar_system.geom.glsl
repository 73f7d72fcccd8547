#version 330 core
// shaderSystem.geom of the report (Figures 9, 10 and 11), with the planet count made a
// parameter. The renderer injects PLANETS and MAX_VERTICES = 3 * (1 + PLANETS) after
// #version; with PLANETS = 3 this is the report's shader (max_vertices = 12, three planets).
// Kept as the report has it, on purpose (see docs/report-notes.md):
//  - planet offsets are added to clip-space positions (gl_in[j].gl_Position);
//  - each planet's normal is VertexIn[i].normal, i being the planet index, not the vertex;
//    beyond three planets i % 3 keeps the index inside the triangle (identical for i < 3);
//  - texCoord1 and normal1 are set once per planet, before the EmitVertex() calls.
#ifndef PLANETS
#define PLANETS 3
#endif
#ifndef MAX_VERTICES
#define MAX_VERTICES 12
#endif

//Layout qualfier
layout (triangles) in;
layout (triangle_strip, max_vertices = MAX_VERTICES) out;

//Variable from provious stage

in VS_OUT {
    vec2 texCoords;
    vec3 normal;
} VertexIn[];

//Out variable

out VertexData {
    vec2 texCoord1;
    vec3 normal1;
    vec3 lightDir;
    vec3 pos;
} VertexOut;

//Uniforms

uniform mat4 translation;
uniform vec4 direction;
uniform vec4 direction_invert;
uniform vec4 point;

void main()
{
    vec4 aux_direction = direction;
    vec4 aux_direction_invert = direction_invert;
    int counter = 1;

    for(int i=0; i < gl_in.length(); i++){
        VertexOut.texCoord1 = VertexIn[i].texCoords;
        VertexOut.normal1 = vec3(0.0,0.0,0.0);
        VertexOut.lightDir = vec3(0.0,0.0,0.0);
        VertexOut.pos = vec3(0.0,0.0,0.0);
        gl_Position = gl_in[i].gl_Position;
        EmitVertex();
    }

    EndPrimitive();

    for(int i = 0; i < PLANETS; i++){
        VertexOut.texCoord1 = vec2(-1,-1);
        VertexOut.normal1 = normalize(VertexIn[i % 3].normal);

        if(mod(i,2) == 0){
            for(int j = 0; j < gl_in.length(); j++){

                VertexOut.lightDir = normalize(aux_direction.xyz);
                gl_Position = gl_in[j].gl_Position + aux_direction*counter;
                VertexOut.pos = gl_Position.xyz;

                EmitVertex();
            }
            EndPrimitive();

            aux_direction = point + translation *(aux_direction - point);
            aux_direction[3] = 0;
        }
        else{
            for(int j = 0; j < gl_in.length(); j++){

                VertexOut.lightDir = normalize(aux_direction_invert.xyz);
                gl_Position = gl_in[j].gl_Position + aux_direction_invert*counter;
                VertexOut.pos = gl_Position.xyz;

                EmitVertex();
            }
            EndPrimitive();

            aux_direction_invert = point + translation * (aux_direction_invert - point);
            aux_direction_invert[3] = 0;
        }
        counter++;
    }
}
