/* glctx: an off-screen OpenGL 4.5 core context with one framebuffer.
 *
 * The backend is OSMesa (Mesa's software rasteriser, llvmpipe). Everything
 * the views draw goes into a framebuffer object owned here, never into the
 * OSMesa buffer, so that an EGL surfaceless context (Mesa >= 25.1 has no
 * OSMesa) can replace the backend by rewriting only glctx.c.
 *
 * Link only OSMesa (pkg-config osmesa): it exports the GL API itself, and a
 * -lGL in front of it would turn every GL call into a silent no-op.
 */
#ifndef RENDER_GLCTX_H
#define RENDER_GLCTX_H

#include <stddef.h>
#include <stdint.h>

typedef struct glctx glctx;

/* Create the context, make it current and give it a w x h framebuffer
 * (colour RGBA8 + 24-bit depth). Fails with a message when no GL renderer
 * answers (glGetString(GL_RENDERER) == NULL) or GL < 3.3. */
glctx *glctx_create(int w, int h, char *err, size_t errlen);
void glctx_destroy(glctx *g);

/* Re-size the framebuffer (no-op when unchanged) and bind it. */
int glctx_resize(glctx *g, int w, int h, char *err, size_t errlen);

/* "llvmpipe (LLVM 15.0.6, 256 bits) 4.5 (Core Profile) Mesa 22.3.6". */
const char *glctx_renderer(const glctx *g);
/* 1 when the renderer is a software rasterizer (Mesa's llvmpipe, softpipe,
 * swrast), where a CPU path can beat GL. */
int glctx_is_software(const glctx *g);

/* Copy the framebuffer into dst, top row first, as native-endian 0x00RRGGBB
 * words (cairo's RGB24); dst_stride in pixels. glReadPixels returns rows
 * bottom-up, so the copy walks its buffer with a negative stride. */
int glctx_read(glctx *g, uint32_t *dst, ptrdiff_t dst_stride, char *err, size_t errlen);

#endif
