/*
 * glref: renders a shadelab draw list with a conformant OpenGL rasterizer (Mesa's OSMesa, llvmpipe)
 * into a float colour buffer, evaluating shared/docs/model.md §1–2 in GLSL exactly as
 * crates/shadelab-core does (illum.rs: Lighting::shade, light_term; render.rs: flat / Gouraud /
 * Phong). It exists so tests/glref.rs can check the core against an independent renderer.
 *
 * Usage: glref DRAWLIST OUT.f32 [--repeat K | --serve] [--format rgba32f|rgba8]
 *   DRAWLIST  text file written by tests/glref.rs (format: tools/glref/README.md); with
 *             `polygons 1` each triangle also carries its source polygon's corners, and the
 *             fragment shader fills the polygon by the core's scanline walk (raster.rs ScanPoly)
 *             instead of interpolating over the triangle (docs/model.md §2, `PolygonMode::Scanline`)
 *   OUT.f32   width*height*4 little-endian f32 (RGBA), rows bottom-up as GL stores them;
 *             RGB = the model, A = gl_PrimitiveID + 1 (0 where nothing covers the pixel centre).
 *   --repeat K  timing mode (benches/llvmpipe.rs): after setup and one untimed warm-up frame,
 *             draws the frame K more times (clear + draw + glFinish each) and prints each frame's
 *             wall time and a summary to stdout as "key: value" lines (tools/glref/README.md).
 *             OUT.f32 is the last frame, identical to the image without --repeat.
 *   --serve   paired timing (benches/llvmpipe.rs): after setup and the warm-up frame, reads one
 *             count K per line from stdin, draws K timed frames and prints "frame_ns: T" per
 *             frame and "done" (flushed); at end of input writes OUT.f32 as usual. One process
 *             then serves every pair of an interleaved measurement, so a large draw list is
 *             parsed and uploaded once.
 *   --plain   for timing against a GL application's own shader: where the draw list is per-pixel
 *             Phong (R.V) with point lights without clamping, one material, a depth cue and
 *             perspective, the fragment shader is the model written plainly (normalize, reflect,
 *             max, pow, mix, the lights unrolled) without the reference's guards for degenerate
 *             vectors and zero attenuation; elsewhere it changes nothing. The same values within
 *             float rounding on non-degenerate input (benches/llvmpipe.rs checks them).
 *   --format  the colour attachment: rgba32f (default; what an EXR needs) or rgba8 (unsigned
 *             normalised, what a PNG needs: colours are clamped and quantised by GL). With rgba8
 *             alpha is 1 where a triangle covers the pixel centre (an 8-bit alpha cannot hold
 *             the primitive id); OUT.f32 holds the 8-bit values read back as floats.
 * Exit codes: 0 ok, 2 bad input, 3 OpenGL error, 77 no usable OSMesa context (caller skips).
 *
 * Invariant: no clamping anywhere except where the model clamps (Gouraud vertex colours when the
 * draw list says so); the colour attachment is GL_RGBA32F and depth is GL_DEPTH_COMPONENT32F.
 */
/* clock_gettime (CLOCK_MONOTONIC, CLOCK_PROCESS_CPUTIME_ID) under -std=c99. */
#define _POSIX_C_SOURCE 200809L
#define GL_GLEXT_PROTOTYPES 1
#include <GL/osmesa.h>
#include <GL/gl.h>
#include <GL/glext.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define MAX_LIGHTS 8
#define MAX_MATERIALS 32

static void die(int code, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    fputs("glref: ", stderr);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
    exit(code);
}

/* ---- draw list parsing ------------------------------------------------------------------- */

static FILE *in_file;
static const char *in_name;
static int in_line = 1;

/* Next whitespace-separated token; tracks line numbers for error messages. */
static const char *token(void) {
    static char buf[128];
    int c, n = 0;
    do {
        c = getc_unlocked(in_file);
        if (c == '\n') in_line++;
    } while (c == ' ' || c == '\t' || c == '\n' || c == '\r');
    if (c == EOF) die(2, "%s:%d: unexpected end of file", in_name, in_line);
    while (c != EOF && c != ' ' && c != '\t' && c != '\n' && c != '\r') {
        if (n + 1 >= (int)sizeof buf) die(2, "%s:%d: token too long", in_name, in_line);
        buf[n++] = (char)c;
        c = getc_unlocked(in_file);
    }
    if (c == '\n') ungetc(c, in_file);
    buf[n] = 0;
    return buf;
}

static void expect(const char *word) {
    const char *t = token();
    if (strcmp(t, word) != 0)
        die(2, "%s:%d: expected '%s', found '%s'", in_name, in_line, word, t);
}

static float num(void) {
    const char *t = token();
    char *end;
    /* strtof rounds correctly, and the writer prints shortest round-trip f32: values are exact. */
    float v = strtof(t, &end);
    if (*end != 0) die(2, "%s:%d: expected a number, found '%s'", in_name, in_line, t);
    return v;
}

static long integer(long lo, long hi) {
    const char *t = token();
    char *end;
    long v = strtol(t, &end, 10);
    if (*end != 0 || v < lo || v > hi)
        die(2, "%s:%d: expected an integer in [%ld, %ld], found '%s'", in_name, in_line, lo, hi, t);
    return v;
}

static void nums(float *dst, int n) {
    for (int i = 0; i < n; i++) dst[i] = num();
}

/* ---- GLSL ---------------------------------------------------------------------------------- */

/* The model, shared by the vertex stage (flat, Gouraud) and the fragment stage (Phong).
 * Everything that selects a code path (shading model, number and kinds of lights, Phong or
 * Blinn-Phong, depth cue, projection, clamping, a single material) is a compile-time constant
 * defined before this text (see `defines` in main), as a GL application would specialise its
 * shaders: llvmpipe runs both sides of a branch under a mask, so a runtime switch would make it
 * pay for paths the frame never takes. Only values (light positions, intensities, materials...)
 * are uniforms. */
static const char *glsl_model =
    "struct Material { vec3 ka; vec3 kd; vec3 ks; vec3 od; float n; };\n"
    "uniform Material u_mat[" "32" "];\n"
    "// NLIGHTS, LKIND[k] (0 point, 1 directional), LCLAMP[k] (1: min(1, f_att)), BLINN,\n"
    "// DEPTHCUE, ORTHO, SHADING (0 flat, 1 Gouraud, 2 Phong), CLAMP, NMAT: constants;\n"
    "// the conventions RENORM (Phong normals renormalised), SPECALL (specular where N.L <= 0),\n"
    "// RADIAL (depth cue on |p - eye|), TWOSIDED (back faces lit with -N), AMBOD (I_a k_a O_d);\n"
    "// SCANPOLY (polygons filled by the scanline walk, emulated per fragment), AFFINE.\n"
    "uniform vec3 u_lvec[8];      // position or unit direction toward the light\n"
    "uniform vec3 u_lint[8];      // I_p\n"
    "uniform vec3 u_latt[8];      // c1, c2, c3\n"
    "uniform vec3 u_ambient;\n"
    "uniform vec4 u_dcp;          // z_front, z_back, s_front, s_back\n"
    "uniform vec3 u_dccol;\n"
    "uniform vec3 u_eye;\n"
    "uniform vec3 u_forward;\n"
    "uniform vec2 u_size;         // viewport width, height in pixels\n"
    "\n"
    "// The model as a GL application writes it (--plain): no guards, constants folded.\n"
    "vec3 shade_plain(vec3 p, vec3 n, vec3 v, float z0) {\n"
    "  vec3 i = u_ambient * u_mat[0].ka * u_mat[0].od;\n"
    "  vec3 kd = u_mat[0].kd * u_mat[0].od;\n"
    "  for (int k = 0; k < NLIGHTS; k++) {\n"
    "    vec3 to = u_lvec[k] - p;\n"
    "    float d = length(to);\n"
    "    vec3 l = to / d;\n"
    "    float att = 1.0 / (u_latt[k].x + u_latt[k].y * d + u_latt[k].z * d * d);\n"
    "    float ndl = dot(n, l);\n"
    "    float rv = max(dot(reflect(-l, n), v), 0.0);\n"
    "    float spec = ndl > 0.0 ? pow(rv, u_mat[0].n) : 0.0;\n"
    "    i += att * u_lint[k] * (kd * max(ndl, 0.0) + u_mat[0].ks * spec);\n"
    "  }\n"
    "  float s0 = mix(u_dcp.z, u_dcp.w, clamp((z0 - u_dcp.x) / (u_dcp.y - u_dcp.x), 0.0, 1.0));\n"
    "  return mix(u_dccol, i, s0);\n"
    "}\n"
    "\n"
    "// illum.rs spec_pow: x^n for x > 0, else 0 (so 0^0 never lights a surface turned away).\n"
    "float spec_pow(float x, float n) { return x > 0.0 ? pow(x, n) : 0.0; }\n"
    "\n"
    "// illum.rs light_term: k_d O_d (N.L) + k_s spec, 0 where N.L <= 0.\n"
    "vec3 light_term(int m, vec3 n, vec3 l, vec3 v) {\n"
    "  float n_dot_l = dot(n, l);\n"
    "  if (n_dot_l <= 0.0 && SPECALL == 0) return vec3(0.0);\n"
    "  float spec;\n"
    "  if (BLINN == 0) {\n"
    "    vec3 r = 2.0 * dot(n, l) * n - l;           // Foley eq. 16.16\n"
    "    spec = spec_pow(dot(r, v), u_mat[m].n);\n"
    "  } else {\n"
    "    vec3 lv = l + v;\n"
    "    float len = length(lv);\n"
    "    float rcp = 1.0 / len;                      // glam try_normalize\n"
    "    if (len > 0.0 && !isinf(rcp)) spec = spec_pow(dot(n, lv * rcp), u_mat[m].n);\n"
    "    else spec = 0.0;\n"
    "  }\n"
    "  return u_mat[m].kd * u_mat[m].od * max(n_dot_l, 0.0) + u_mat[m].ks * spec;\n"
    "}\n"
    "\n"
    "// illum.rs Lighting::shade: ambient + sum of f_att I_p [..], then depth cue at eye depth z0.\n"
    "vec3 shade(int m, vec3 p, vec3 n, vec3 v, float z0) {\n"
    "  vec3 i = u_ambient * u_mat[m].ka * (AMBOD == 1 ? u_mat[m].od : vec3(1.0));\n"
    "  for (int k = 0; k < NLIGHTS; k++) {\n"
    "    vec3 l; float att;\n"
    "    if (LKIND[k] == 1) { l = u_lvec[k]; att = 1.0; }\n"
    "    else {\n"
    "      vec3 to = u_lvec[k] - p;\n"
    "      float d = length(to);\n"
    "      if (d > 1.1754944e-30) {\n"
    "        l = to / d;\n"
    "        att = 1.0 / (u_latt[k].x + u_latt[k].y * d + u_latt[k].z * d * d);\n"
    "        if (LCLAMP[k] == 1) att = min(att, 1.0);\n"
    "      } else { l = vec3(0.0); att = 0.0; }\n"
    "    }\n"
    "    if (att == 0.0) continue;\n"
    "    i += att * u_lint[k] * light_term(m, n, l, v);\n"
    "  }\n"
    "  if (DEPTHCUE == 1) {\n"
    "    float s0;\n"
    "    if (z0 <= u_dcp.x) s0 = u_dcp.z;\n"
    "    else if (z0 >= u_dcp.y) s0 = u_dcp.w;\n"
    "    else s0 = u_dcp.z + (z0 - u_dcp.x) / (u_dcp.y - u_dcp.x) * (u_dcp.w - u_dcp.z);\n"
    "    i = s0 * i + (1.0 - s0) * u_dccol;\n"
    "  }\n"
    "  return i;\n"
    "}\n"
    "\n"
    "// camera.rs to_viewer / eye_depth.\n"
    "vec3 to_viewer(vec3 p) {\n"
    "  if (ORTHO == 1) return -u_forward;\n"
    "  vec3 d = u_eye - p;\n"
    "  float len = length(d);\n"
    "  float rcp = 1.0 / len;\n"
    "  return (len > 0.0 && !isinf(rcp)) ? d * rcp : -u_forward;  // glam normalize_or\n"
    "}\n"
    "float eye_depth(vec3 p) { return dot(p - u_eye, u_forward); }\n"
    "// vertex.rs depth_cue_distance: eye depth or the radial distance.\n"
    "float cue_distance(vec3 p) { return RADIAL == 1 ? length(p - u_eye) : eye_depth(p); }\n"
    "\n"
    "// illum.rs unit_normal with a fallback.\n"
    "vec3 unit_normal_or(vec3 n, vec3 fallback) {\n"
    "  float len2 = dot(n, n);\n"
    "  return (!isinf(len2) && len2 > 1e-30) ? n / sqrt(len2) : fallback;\n"
    "}\n";

/* %s slots: the constants, the model, then the interpolation qualifier (smooth /
 * noperspective) four times. */
static const char *vs_fmt =
    "#version 330 core\n"
    "%s%s"
    "uniform mat4 u_view;\n"
    "uniform mat4 u_proj;\n"
    "layout(location = 0) in vec3 a_pos;       // world position\n"
    "layout(location = 1) in vec3 a_nrm;       // unit world normal (normal matrix, renormalised)\n"
    "layout(location = 2) in vec3 a_centroid;  // triangle centroid (same on all three vertices)\n"
    "layout(location = 3) in vec3 a_facet;     // unit facet normal (same on all three vertices)\n"
    "layout(location = 4) in float a_mat;\n"
    "#if SCANPOLY == 1\n"
    "// The triangle's source polygon (the same on all its vertices): its corner count (0: not a\n"
    "// polygon the scanline walk draws) and its corners' world positions and unit world normals.\n"
    "layout(location = 5) in float a_nc;\n"
    "layout(location = 6) in vec3 a_cp[4];\n"
    "layout(location = 10) in vec3 a_cn[4];\n"
    "flat out int v_nc;\n"
    "flat out vec4 v_sw[4];  // corner k: snapped window x, y (sub-pixels, y down), 0, 1/w\n"
    "flat out vec3 v_ca[4];  // Gouraud: the corner's colour; Phong: its world position\n"
    "flat out vec3 v_cb[4];  // Gouraud: its back colour (two-sided); Phong: its world normal\n"
    "#endif\n"
    "flat out int v_mat;\n"
    "flat out vec3 v_flat;\n"
    "flat out vec3 v_flat_back;\n"
    "flat out vec3 v_facet;\n"
    "%s out vec3 v_color;\n"
    "%s out vec3 v_back;\n"
    "%s out vec3 v_pos;\n"
    "%s out vec3 v_nrm;\n"
    "void main() {\n"
    "  int m = NMAT == 1 ? 0 : int(a_mat);\n"
    "  v_mat = m;\n"
    "  v_facet = a_facet;\n"
    "  v_pos = a_pos;\n"
    "  v_nrm = a_nrm;\n"
    "  v_flat = vec3(0.0);\n"
    "  v_flat_back = vec3(0.0);\n"
    "  v_color = vec3(0.0);\n"
    "  v_back = vec3(0.0);\n"
    "  vec3 vc = to_viewer(a_centroid), vp = to_viewer(a_pos);\n"
    "  float zc = cue_distance(a_centroid), zp = cue_distance(a_pos);\n"
    "  if (SHADING == 0) {\n"
    "    v_flat = shade(m, a_centroid, a_facet, vc, zc);\n"
    "    if (TWOSIDED == 1) v_flat_back = shade(m, a_centroid, -a_facet, vc, zc);\n"
    "  }\n"
    "  if (SHADING == 1) {\n"
    "    vec3 c = shade(m, a_pos, a_nrm, vp, zp);\n"
    "    v_color = CLAMP == 1 ? clamp(c, 0.0, 1.0) : c;\n"
    "    if (TWOSIDED == 1) {\n"
    "      vec3 b = shade(m, a_pos, -a_nrm, vp, zp);\n"
    "      v_back = CLAMP == 1 ? clamp(b, 0.0, 1.0) : b;\n"
    "    }\n"
    "  }\n"
    "#if SCANPOLY == 1\n"
    "  // The polygon's corners as raster.rs ScanPoly::new sees them: Viewport::to_screen (y down)\n"
    "  // snapped to 1/256 px (snap_to_subpixel: half away from zero), 1/w (1 when affine); and\n"
    "  // the attributes the walk interpolates.\n"
    "  v_nc = int(a_nc);\n"
    "  for (int k = 0; k < 4; k++) {\n"
    "    v_sw[k] = vec4(0.0);\n"
    "    v_ca[k] = vec3(0.0);\n"
    "    v_cb[k] = vec3(0.0);\n"
    "    if (k >= v_nc) continue;\n"
    "    vec3 cp = a_cp[k], cn = a_cn[k];\n"
    "    vec4 c = u_proj * (u_view * vec4(cp, 1.0));\n"
    "    float iw = 1.0 / c.w;\n"
    "    vec2 s = vec2((c.x * iw + 1.0) * 0.5 * u_size.x, (1.0 - c.y * iw) * 0.5 * u_size.y);\n"
    "    vec2 q = s * 256.0;\n"
    "    v_sw[k] = vec4(sign(q) * floor(abs(q) + 0.5), 0.0, AFFINE == 1 ? 1.0 : iw);\n"
    "    if (SHADING == 1) {\n"
    "      vec3 vk = to_viewer(cp);\n"
    "      float zk = cue_distance(cp);\n"
    "      vec3 f = shade(m, cp, cn, vk, zk);\n"
    "      v_ca[k] = CLAMP == 1 ? clamp(f, 0.0, 1.0) : f;\n"
    "      if (TWOSIDED == 1) {\n"
    "        vec3 b = shade(m, cp, -cn, vk, zk);\n"
    "        v_cb[k] = CLAMP == 1 ? clamp(b, 0.0, 1.0) : b;\n"
    "      }\n"
    "    } else {\n"
    "      v_ca[k] = cp;\n"
    "      v_cb[k] = cn;\n"
    "    }\n"
    "  }\n"
    "#endif\n"
    "  gl_Position = u_proj * (u_view * vec4(a_pos, 1.0));\n"
    "}\n";

static const char *fs_fmt =
    "#version 330 core\n"
    "%s%s"
    "flat in int v_mat;\n"
    "flat in vec3 v_flat;\n"
    "flat in vec3 v_flat_back;\n"
    "flat in vec3 v_facet;\n"
    "%s in vec3 v_color;\n"
    "%s in vec3 v_back;\n"
    "%s in vec3 v_pos;\n"
    "%s in vec3 v_nrm;\n"
    "layout(location = 0) out vec4 o_color;\n"
    "#if SCANPOLY == 1\n"
    "flat in int v_nc;\n"
    "flat in vec4 v_sw[4];\n"
    "flat in vec3 v_ca[4];\n"
    "flat in vec3 v_cb[4];\n"
    "// raster.rs ScanPoly (crossings, span_u, at) at this fragment's centre: the row through it\n"
    "// crosses the polygon's edges (each taken top to bottom, rows half-open: y_top <= y <\n"
    "// y_bottom, horizontal edges never) at parameter t along each; crossings sorted by x pair\n"
    "// even-odd into spans; in the span holding x (or the nearest, its parameter clamped) the\n"
    "// parameter u runs from the left crossing to the right one. Corner weights: along each\n"
    "// crossed edge, then along the span, divided by w at the corners (perspective) or not\n"
    "// (affine, v_sw[k].w = 1). False where no edge crosses the row (a centre GL's triangles\n"
    "// cover but the walk's half-open rows leave out): the triangle's own interpolation then.\n"
    "bool scan_weights(out int idx[4], out float w[4]) {\n"
    "  float cy = (u_size.y - gl_FragCoord.y) * 256.0;\n"
    "  float cx = gl_FragCoord.x * 256.0;\n"
    "  vec4 sw[4] = v_sw;\n"
    "  int nc = v_nc;\n"
    "  float xs[4], ts[4];\n"
    "  int ea[4], eb[4];\n"
    "  int n = 0;\n"
    "  for (int i = 0; i < 4; i++) {\n"
    "    if (i >= nc) break;\n"
    "    int a = i, b = (i + 1) %% nc;\n"
    "    if (sw[a].y > sw[b].y || (sw[a].y == sw[b].y && sw[a].x > sw[b].x)) { int t = a; a = b; b = t; }\n"
    "    if (!(sw[a].y <= cy && cy < sw[b].y)) continue;\n"
    "    float t = (cy - sw[a].y) / (sw[b].y - sw[a].y);\n"
    "    float x = sw[a].x + t * (sw[b].x - sw[a].x);\n"
    "    int j = n;\n"
    "    while (j > 0 && xs[j - 1] > x) {\n"
    "      xs[j] = xs[j - 1]; ts[j] = ts[j - 1]; ea[j] = ea[j - 1]; eb[j] = eb[j - 1];\n"
    "      j--;\n"
    "    }\n"
    "    xs[j] = x; ts[j] = t; ea[j] = a; eb[j] = b;\n"
    "    n++;\n"
    "  }\n"
    "  if (n < 2) return false;\n"
    "  int l = 0;\n"
    "  float best = -3.0e38;\n"
    "  for (int p = 0; p + 1 < n; p += 2) {\n"
    "    float d = min(cx - xs[p], xs[p + 1] - cx);\n"
    "    if (d >= best) { best = d; l = p; }\n"
    "  }\n"
    "  int r = l + 1;\n"
    "  float u = xs[r] > xs[l] ? clamp((cx - xs[l]) / (xs[r] - xs[l]), 0.0, 1.0) : 0.0;\n"
    "  float tl = ts[l], tr = ts[r];\n"
    "  idx[0] = ea[l]; idx[1] = eb[l]; idx[2] = ea[r]; idx[3] = eb[r];\n"
    "  w[0] = (1.0 - u) * (1.0 - tl) * sw[ea[l]].w;\n"
    "  w[1] = (1.0 - u) * tl * sw[eb[l]].w;\n"
    "  w[2] = u * (1.0 - tr) * sw[ea[r]].w;\n"
    "  w[3] = u * tr * sw[eb[r]].w;\n"
    "  float den = w[0] + w[1] + w[2] + w[3];\n"
    "  for (int k = 0; k < 4; k++) w[k] /= den;\n"
    "  return true;\n"
    "}\n"
    "#endif\n"
    "void main() {\n"
    "  vec3 c;\n"
    "  // The attributes the fragment interpolates: GL's, or the scanline walk's over the polygon.\n"
    "  vec3 color = v_color, back_color = v_back, pos = v_pos, nrm = v_nrm;\n"
    "#if SCANPOLY == 1\n"
    "  int idx[4];\n"
    "  float w[4];\n"
    "  if (v_nc > 0 && scan_weights(idx, w)) {\n"
    "    vec3 a = vec3(0.0), b = vec3(0.0);\n"
    "    for (int k = 0; k < 4; k++) {\n"
    "      a += w[k] * v_ca[idx[k]];\n"
    "      b += w[k] * v_cb[idx[k]];\n"
    "    }\n"
    "    if (SHADING == 1) { color = a; back_color = b; }\n"
    "    else { pos = a; nrm = b; }\n"
    "  }\n"
    "#endif\n"
    "  // Two-sided lighting: GL's facing (window-space winding, glFrontFace(GL_CCW)).\n"
    "  bool back = TWOSIDED == 1 && !gl_FrontFacing;\n"
    "  if (SHADING == 0) c = back ? v_flat_back : v_flat;\n"
    "  else if (SHADING == 1) c = back ? back_color : color;\n"
    "  else {\n"
    "    if (PLAIN == 1) {\n"
    "      c = shade_plain(v_pos, normalize(v_nrm), normalize(u_eye - v_pos), eye_depth(v_pos));\n"
    "    } else {\n"
    "      // vertex.rs phong_normal: renormalised (or as interpolated), the facet if degenerate.\n"
    "      float len2 = dot(nrm, nrm);\n"
    "      bool ok = !isinf(len2) && len2 > 1e-30;\n"
    "      vec3 n = ok ? (RENORM == 1 ? nrm / sqrt(len2) : nrm) : v_facet;\n"
    "      if (back) n = -n;\n"
    "      c = shade(NMAT == 1 ? 0 : v_mat, pos, n, to_viewer(pos), cue_distance(pos));\n"
    "    }\n"
    "  }\n"
    "  o_color = vec4(c, PRIM_ALPHA == 1 ? float(gl_PrimitiveID + 1) : 1.0);\n"
    "}\n";

static GLuint compile(GLenum kind, const char *src) {
    GLuint s = glCreateShader(kind);
    glShaderSource(s, 1, &src, NULL);
    glCompileShader(s);
    GLint ok = 0;
    glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[4096];
        glGetShaderInfoLog(s, sizeof log, NULL, log);
        die(3, "%s shader failed to compile:\n%s", kind == GL_VERTEX_SHADER ? "vertex" : "fragment",
            log);
    }
    return s;
}

static GLint loc(GLuint prog, const char *name) { return glGetUniformLocation(prog, name); }

static long long now_ns(clockid_t clock) {
    struct timespec ts;
    clock_gettime(clock, &ts);
    return (long long)ts.tv_sec * 1000000000LL + ts.tv_nsec;
}

static int cmp_ll(const void *a, const void *b) {
    long long x = *(const long long *)a, y = *(const long long *)b;
    return (x > y) - (x < y);
}

/* One frame as the core renders one: clear colour and depth, transform, rasterize, depth-test and
 * shade every triangle. */
static void draw_frame(long ntri) {
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glDrawArrays(GL_TRIANGLES, 0, (GLsizei)(3 * ntri));
}

/* Draw `k` timed frames (clear + draw + glFinish each) into t[0..k]. */
static void timed_frames(long ntri, long k, long long *t) {
    for (long i = 0; i < k; i++) {
        long long t0 = now_ns(CLOCK_MONOTONIC);
        draw_frame(ntri);
        glFinish();
        t[i] = now_ns(CLOCK_MONOTONIC) - t0;
    }
}

int main(int argc, char **argv) {
    const char *usage =
        "usage: glref DRAWLIST OUT.f32 [--repeat K | --serve] [--format rgba32f|rgba8] [--plain]";
    long repeat = 0; /* 0: one frame, no timing */
    int serve = 0, rgba8 = 0, plain_asked = 0;
    if (argc < 3) die(2, "%s", usage);
    for (int a = 3; a < argc; a++) {
        if (strcmp(argv[a], "--repeat") == 0 && a + 1 < argc && !serve && !repeat) {
            char *end;
            repeat = strtol(argv[++a], &end, 10);
            if (*end != 0 || repeat < 1 || repeat > 1000000)
                die(2, "--repeat: expected an integer in [1, 1000000], found '%s'", argv[a]);
        } else if (strcmp(argv[a], "--plain") == 0) {
            plain_asked = 1;
        } else if (strcmp(argv[a], "--serve") == 0 && !repeat) {
            serve = 1;
        } else if (strcmp(argv[a], "--format") == 0 && a + 1 < argc) {
            a++;
            if (strcmp(argv[a], "rgba8") == 0) rgba8 = 1;
            else if (strcmp(argv[a], "rgba32f") == 0) rgba8 = 0;
            else die(2, "--format: expected rgba32f or rgba8, found '%s'", argv[a]);
        } else {
            die(2, "%s", usage);
        }
    }
    in_name = argv[1];
    in_file = fopen(in_name, "r");
    if (!in_file) die(2, "cannot open draw list %s", in_name);

    expect("glref");
    if (integer(1, 1) != 1) die(2, "unsupported version");
    expect("size");
    int width = (int)integer(1, 4096), height = (int)integer(1, 4096);
    float view[16], proj[16], eye[3], forward[3];
    expect("view");
    nums(view, 16);
    expect("proj");
    nums(proj, 16);
    expect("eye");
    nums(eye, 3);
    expect("forward");
    nums(forward, 3);
    expect("ortho");
    int ortho = (int)integer(0, 1);
    expect("shading");
    int shading = (int)integer(0, 2);
    expect("affine");
    int affine = (int)integer(0, 1);
    expect("clamp");
    int clamp_colors = (int)integer(0, 1);
    expect("blinn");
    int blinn = (int)integer(0, 1);
    expect("rules");
    int renorm = (int)integer(0, 1), specall = (int)integer(0, 1), radial = (int)integer(0, 1);
    int twosided = (int)integer(0, 1), ambod = (int)integer(0, 1);
    expect("polygons");
    int scanpoly = (int)integer(0, 1);
    expect("cull");
    int cull = (int)integer(0, 2); /* 0 none, 1 back faces, 2 front faces (Cull in the core) */
    expect("ambient");
    float ambient[3];
    nums(ambient, 3);
    expect("depthcue");
    int dc = (int)integer(0, 1);
    float dcp[4] = {0, 1, 1, 1}, dccol[3] = {0, 0, 0};
    if (dc) {
        nums(dcp, 4);
        nums(dccol, 3);
    }
    expect("lights");
    int nlights = (int)integer(0, MAX_LIGHTS);
    int lkind[MAX_LIGHTS] = {0}, lclamp[MAX_LIGHTS] = {0};
    float lvec[MAX_LIGHTS * 3] = {0}, lint[MAX_LIGHTS * 3] = {0}, latt[MAX_LIGHTS * 3] = {0};
    for (int k = 0; k < nlights; k++) {
        const char *kind = token();
        if (strcmp(kind, "point") == 0) lkind[k] = 0;
        else if (strcmp(kind, "dir") == 0) lkind[k] = 1;
        else die(2, "%s:%d: expected 'point' or 'dir', found '%s'", in_name, in_line, kind);
        nums(lvec + 3 * k, 3);
        nums(lint + 3 * k, 3);
        nums(latt + 3 * k, 3);
        lclamp[k] = (int)integer(0, 1);
    }
    expect("materials");
    int nmat = (int)integer(1, MAX_MATERIALS);
    float mat[MAX_MATERIALS][13];
    for (int m = 0; m < nmat; m++) nums(mat[m], 13);
    expect("triangles");
    long ntri = integer(1, 1 << 22);
    /* Per vertex: pos 3, normal 3, centroid 3, facet 3, material 1; with `polygons 1` also the
     * source polygon's corner count 1, its corners' positions 4 x 3 and normals 4 x 3. */
    enum { BASE = 13, MAX_CORNERS = 4 };
    const int stride = scanpoly ? BASE + 1 + 6 * MAX_CORNERS : BASE;
    float *verts = calloc((size_t)stride * 3 * (size_t)ntri, sizeof(float));
    if (!verts) die(2, "out of memory for %ld triangles", ntri);
    for (long t = 0; t < ntri; t++) {
        float m = (float)integer(0, nmat - 1);
        float pn[18], cf[6], corners[6 * MAX_CORNERS] = {0};
        nums(pn, 18);
        nums(cf, 6);
        long nc = 0;
        if (scanpoly) {
            nc = integer(0, MAX_CORNERS);
            if (nc == 1 || nc == 2)
                die(2, "%s:%d: a polygon has 0 (none) or 3 to %d corners, found %ld", in_name,
                    in_line, MAX_CORNERS, nc);
            nums(corners, 6 * (int)nc);
        }
        for (int k = 0; k < 3; k++) {
            float *v = verts + (size_t)stride * (3 * t + k);
            memcpy(v, pn + 6 * k, 6 * sizeof(float));
            memcpy(v + 6, cf, 6 * sizeof(float));
            v[12] = m;
            if (scanpoly) {
                v[BASE] = (float)nc;
                for (int c = 0; c < nc; c++) {
                    memcpy(v + BASE + 1 + 3 * c, corners + 6 * c, 3 * sizeof(float));
                    memcpy(v + BASE + 1 + 3 * (MAX_CORNERS + c), corners + 6 * c + 3,
                           3 * sizeof(float));
                }
            }
        }
    }
    fclose(in_file);

    /* ---- context: GL 3.3 core, drawing into our own float FBO --------------------------- */
    const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 0,
                           OSMESA_PROFILE, OSMESA_CORE_PROFILE, OSMESA_CONTEXT_MAJOR_VERSION, 3,
                           OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
    OSMesaContext ctx = OSMesaCreateContextAttribs(attribs, NULL);
    if (!ctx) die(77, "OSMesaCreateContextAttribs failed (no OpenGL 3.3 core via OSMesa)");
    unsigned char *dummy = calloc((size_t)width * height, 4);
    if (!OSMesaMakeCurrent(ctx, dummy, GL_UNSIGNED_BYTE, width, height))
        die(77, "OSMesaMakeCurrent failed");
    fprintf(stderr, "glref: %s, %s\n", (const char *)glGetString(GL_RENDERER),
            (const char *)glGetString(GL_VERSION));

    GLuint fbo, rb[2];
    glGenFramebuffers(1, &fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glGenRenderbuffers(2, rb);
    glBindRenderbuffer(GL_RENDERBUFFER, rb[0]);
    glRenderbufferStorage(GL_RENDERBUFFER, rgba8 ? GL_RGBA8 : GL_RGBA32F, width, height);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb[0]);
    glBindRenderbuffer(GL_RENDERBUFFER, rb[1]);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT32F, width, height);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, rb[1]);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        die(3, "framebuffer (%s + DEPTH32F) is incomplete", rgba8 ? "RGBA8" : "RGBA32F");

    /* ---- program --------------------------------------------------------------------- */
    const char *q = affine ? "noperspective" : "smooth";
    int plain = plain_asked && shading == 2 && !blinn && !ortho && !affine && dc && nmat == 1 &&
                renorm && !specall && !radial && !twosided && ambod && !scanpoly;
    for (int k = 0; k < nlights; k++) plain = plain && lkind[k] == 0 && !lclamp[k];
    if (plain_asked) fprintf(stderr, "glref: --plain %s\n", plain ? "on" : "not applicable: reference shader");
    /* The draw list's switches as GLSL constants (see glsl_model); unused slots of the light
     * arrays are 0. */
    char defines[1024];
    int dn = snprintf(defines, sizeof defines,
                      "#define SHADING %d\n#define CLAMP %d\n#define BLINN %d\n#define ORTHO %d\n"
                      "#define DEPTHCUE %d\n#define NMAT %d\n#define NLIGHTS %d\n"
                      "#define PRIM_ALPHA %d\n#define PLAIN %d\n#define RENORM %d\n"
                      "#define SPECALL %d\n#define RADIAL %d\n#define TWOSIDED %d\n#define AMBOD %d\n"
                      "#define SCANPOLY %d\n#define AFFINE %d\n",
                      shading, clamp_colors, blinn, ortho, dc, nmat, nlights, !rgba8, plain, renorm,
                      specall, radial, twosided, ambod, scanpoly, affine);
    const char *arrays[2] = {"LKIND", "LCLAMP"};
    const int *values[2] = {lkind, lclamp};
    for (int a = 0; a < 2; a++) {
        dn += snprintf(defines + dn, sizeof defines - dn, "const int %s[8] = int[8](", arrays[a]);
        for (int k = 0; k < MAX_LIGHTS; k++)
            dn += snprintf(defines + dn, sizeof defines - dn, "%d%s", values[a][k],
                           k + 1 < MAX_LIGHTS ? ", " : ");\n");
    }
    if (dn >= (int)sizeof defines) die(3, "shader constants do not fit in %zu bytes", sizeof defines);
    size_t cap = strlen(defines) + strlen(glsl_model) + strlen(vs_fmt) + strlen(fs_fmt) + 256;
    char *vs = malloc(cap), *fs = malloc(cap);
    snprintf(vs, cap, vs_fmt, defines, glsl_model, q, q, q, q);
    snprintf(fs, cap, fs_fmt, defines, glsl_model, q, q, q, q);
    GLuint prog = glCreateProgram();
    glAttachShader(prog, compile(GL_VERTEX_SHADER, vs));
    glAttachShader(prog, compile(GL_FRAGMENT_SHADER, fs));
    glLinkProgram(prog);
    GLint ok = 0;
    glGetProgramiv(prog, GL_LINK_STATUS, &ok);
    if (!ok) {
        char log[4096];
        glGetProgramInfoLog(prog, sizeof log, NULL, log);
        die(3, "program failed to link:\n%s", log);
    }
    glUseProgram(prog);
    glUniformMatrix4fv(loc(prog, "u_view"), 1, GL_FALSE, view);
    glUniformMatrix4fv(loc(prog, "u_proj"), 1, GL_FALSE, proj);
    glUniform3fv(loc(prog, "u_eye"), 1, eye);
    glUniform3fv(loc(prog, "u_forward"), 1, forward);
    glUniform2f(loc(prog, "u_size"), (float)width, (float)height);
    glUniform3fv(loc(prog, "u_ambient"), 1, ambient);
    glUniform4fv(loc(prog, "u_dcp"), 1, dcp);
    glUniform3fv(loc(prog, "u_dccol"), 1, dccol);
    if (nlights > 0) {
        glUniform3fv(loc(prog, "u_lvec"), nlights, lvec);
        glUniform3fv(loc(prog, "u_lint"), nlights, lint);
        glUniform3fv(loc(prog, "u_latt"), nlights, latt);
    }
    static const char *fields[] = {"ka", "kd", "ks", "od"};
    for (int m = 0; m < nmat; m++) {
        char name[64];
        for (int f = 0; f < 4; f++) {
            snprintf(name, sizeof name, "u_mat[%d].%s", m, fields[f]);
            glUniform3fv(loc(prog, name), 1, mat[m] + 3 * f);
        }
        snprintf(name, sizeof name, "u_mat[%d].n", m);
        glUniform1f(loc(prog, name), mat[m][12]);
    }

    /* ---- geometry and draw ------------------------------------------------------------- */
    GLuint vao, vbo;
    glGenVertexArrays(1, &vao);
    glBindVertexArray(vao);
    glGenBuffers(1, &vbo);
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    glBufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(sizeof(float) * stride * 3 * ntri), verts,
                 GL_STATIC_DRAW);
    /* Locations 0-4; with `polygons 1` also 5 (corner count), 6-9 (corner positions) and 10-13
     * (corner normals). */
    int offs[14] = {0, 3, 6, 9, 12, BASE}, sizes[14] = {3, 3, 3, 3, 1, 1};
    for (int c = 0; c < 2 * MAX_CORNERS; c++) {
        offs[6 + c] = BASE + 1 + 3 * c;
        sizes[6 + c] = 3;
    }
    int nattr = scanpoly ? 6 + 2 * MAX_CORNERS : 5;
    for (int a = 0; a < nattr; a++) {
        glEnableVertexAttribArray(a);
        glVertexAttribPointer(a, sizes[a], GL_FLOAT, GL_FALSE, stride * (GLsizei)sizeof(float),
                              (const void *)(sizeof(float) * offs[a]));
    }

    /* Same viewport as the core: the whole image, pixel centres at +0.5 (GL's convention). */
    glViewport(0, 0, width, height);
    glDepthRange(0.0, 1.0);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    if (cull) {
        /* GL_CULL_FACE with the default glFrontFace(GL_CCW), the facing two-sided lighting reads. */
        glEnable(GL_CULL_FACE);
        glCullFace(cull == 1 ? GL_BACK : GL_FRONT);
    } else {
        glDisable(GL_CULL_FACE);
    }
    glDisable(GL_BLEND);
    glDisable(GL_DITHER);
    glDisable(GL_MULTISAMPLE);
    glClampColor(GL_CLAMP_READ_COLOR, GL_FALSE);
    glClearColor(0, 0, 0, 0);
    glClearDepth(1.0);
    draw_frame(ntri);

    if (repeat > 0) {
        /* The frame above is the warm-up: llvmpipe JIT-compiles its shader and setup variants at
         * the first draw that needs them, and the colour and depth buffers are touched for the
         * first time. glFinish waits for llvmpipe's rasterizer threads. The timed region of each
         * frame is clear + draw + glFinish: no parsing, context, shader compilation, upload or
         * readback. */
        glFinish();
        long long *t = malloc(sizeof(long long) * (size_t)repeat);
        if (!t) die(2, "out of memory for %ld frame times", repeat);
        long long cpu0 = now_ns(CLOCK_PROCESS_CPUTIME_ID);
        timed_frames(ntri, repeat, t);
        long long cpu = now_ns(CLOCK_PROCESS_CPUTIME_ID) - cpu0;
        const char *lp = getenv("LP_NUM_THREADS");
        printf("renderer: %s\n", (const char *)glGetString(GL_RENDERER));
        printf("version: %s\n", (const char *)glGetString(GL_VERSION));
        printf("lp_num_threads: %s\n", lp ? lp : "unset");
        long long total = 0;
        for (long k = 0; k < repeat; k++) {
            printf("frame_ns: %lld\n", t[k]);
            total += t[k];
        }
        qsort(t, (size_t)repeat, sizeof *t, cmp_ll);
        long long median = repeat % 2 ? t[repeat / 2] : (t[repeat / 2 - 1] + t[repeat / 2]) / 2;
        printf("frames: %ld\n", repeat);
        printf("total_ns: %lld\n", total);
        printf("median_ns: %lld\n", median);
        /* CPU time of the whole process (all threads) over the timed frames: cpu_ns / total_ns is
         * how many cores llvmpipe kept busy, which shows whether LP_NUM_THREADS took effect. */
        printf("cpu_ns: %lld\n", cpu);
        if (fflush(stdout) != 0) die(2, "cannot write the timings to stdout");
        free(t);
    }

    if (serve) {
        /* As --repeat, one request at a time: the caller times its own frame in between. */
        glFinish();
        const char *lp = getenv("LP_NUM_THREADS");
        printf("renderer: %s\nversion: %s\nlp_num_threads: %s\nready\n",
               (const char *)glGetString(GL_RENDERER), (const char *)glGetString(GL_VERSION),
               lp ? lp : "unset");
        fflush(stdout);
        char line[64];
        while (fgets(line, sizeof line, stdin)) {
            char *end;
            long k = strtol(line, &end, 10);
            if (end == line || k < 1 || k > 1000000) die(2, "--serve: expected a frame count, found '%s'", line);
            long long *t = malloc(sizeof(long long) * (size_t)k);
            if (!t) die(2, "out of memory for %ld frame times", k);
            timed_frames(ntri, k, t);
            for (long i = 0; i < k; i++) printf("frame_ns: %lld\n", t[i]);
            printf("done\n");
            if (fflush(stdout) != 0) die(2, "cannot write the timings to stdout");
            free(t);
        }
    }

    float *out = malloc(sizeof(float) * 4 * (size_t)width * height);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadBuffer(GL_COLOR_ATTACHMENT0);
    glReadPixels(0, 0, width, height, GL_RGBA, GL_FLOAT, out);
    GLenum err = glGetError();
    if (err != GL_NO_ERROR) die(3, "OpenGL error 0x%04x", err);

    FILE *o = fopen(argv[2], "wb");
    if (!o) die(2, "cannot create %s", argv[2]);
    size_t n = (size_t)4 * width * height;
    if (fwrite(out, sizeof(float), n, o) != n || fclose(o) != 0) die(2, "cannot write %s", argv[2]);
    OSMesaDestroyContext(ctx);
    return 0;
}
