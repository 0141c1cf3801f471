#pragma once

// The shaders of the 3-D view: lit solids with premultiplied output, and the resolve of the
// multisampled colour in the covered tiles. Included by the renderer only.

namespace slamlab::render::v3d {

const char* const kVertexShader = R"GLSL(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec4 a_colour;
uniform mat4 u_view_projection;
out vec3 v_normal;
out vec4 v_colour;
void main() {
  gl_Position = u_view_projection * vec4(a_position, 1.0);
  v_normal = a_normal;
  v_colour = a_colour;
}
)GLSL";

// Lambert with a strong ambient term and no highlights: a face lit from above keeps about
// the 2-D colour, sides darken by at most 40%, so colours stay recognisable. Premultiplied
// alpha, so that the resolved layer composites over the floor with Cairo's OVER.
const char* const kFragmentShader = R"GLSL(#version 330 core
in vec3 v_normal;
in vec4 v_colour;
uniform vec3 u_light;
out vec4 o_colour;
void main() {
  vec3 n = normalize(v_normal);
  if (!gl_FrontFacing) n = -n;
  float shade = 0.42 + 0.62 * max(dot(n, u_light), 0.0);
  o_colour = vec4(min(v_colour.rgb * shade, vec3(1.0)) * v_colour.a, v_colour.a);
}
)GLSL";

// The resolve: one quad per covered rectangle, each pixel the mean of its samples.
const char* const kResolveVertexShader = R"GLSL(#version 330 core
layout(location = 0) in vec2 a_pixel;
uniform vec2 u_size;
void main() { gl_Position = vec4(2.0 * a_pixel / u_size - 1.0, 0.0, 1.0); }
)GLSL";

// SAMPLES is defined in front of this when built: a constant loop unrolls (a uniform loop
// made the resolve twice as slow on llvmpipe).
const char* const kResolveFragmentShader = R"GLSL(
uniform sampler2DMS u_colour;
out vec4 o_colour;
void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  vec4 sum = vec4(0.0);
  for (int i = 0; i < SAMPLES; ++i) sum += texelFetch(u_colour, p, i);
  o_colour = sum / float(SAMPLES);
}
)GLSL";

}  // namespace slamlab::render::v3d
