#version 450
layout(location = 0) in vec4 v_color;
layout(location = 0) out vec4 out_color;

// Overlay colours are given in display space already.
void main() { out_color = v_color; }
