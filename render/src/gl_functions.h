// The GL function table (private to render/): every GL entry point frameplan uses,
// loaded once per platform through its GetProcAddress (docs/design.md decision 1). Call as
// `gl.DrawElements(...)`. Add an entry to FRAMEPLAN_GL_FUNCTIONS to use a new function.
#pragma once

#include <GL/glcorearb.h>

namespace frameplan::render {
class Platform;
}

namespace frameplan::render::gl {

#define FRAMEPLAN_GL_FUNCTIONS(X)                                          \
  X(PFNGLGETSTRINGPROC, GetString)                                         \
  X(PFNGLGETSTRINGIPROC, GetStringi)                                       \
  X(PFNGLGETINTEGERVPROC, GetIntegerv)                                     \
  X(PFNGLGETERRORPROC, GetError)                                           \
  X(PFNGLENABLEPROC, Enable)                                               \
  X(PFNGLDISABLEPROC, Disable)                                             \
  X(PFNGLVIEWPORTPROC, Viewport)                                           \
  X(PFNGLSCISSORPROC, Scissor)                                             \
  X(PFNGLCLEARPROC, Clear)                                                 \
  X(PFNGLCLEARCOLORPROC, ClearColor)                                       \
  X(PFNGLCLEARDEPTHPROC, ClearDepth)                                       \
  X(PFNGLCLEARSTENCILPROC, ClearStencil)                                   \
  X(PFNGLDEPTHFUNCPROC, DepthFunc)                                         \
  X(PFNGLDEPTHMASKPROC, DepthMask)                                         \
  X(PFNGLCOLORMASKPROC, ColorMask)                                         \
  X(PFNGLBLENDFUNCPROC, BlendFunc)                                         \
  X(PFNGLBLENDEQUATIONPROC, BlendEquation)                                 \
  X(PFNGLCULLFACEPROC, CullFace)                                           \
  X(PFNGLFRONTFACEPROC, FrontFace)                                         \
  X(PFNGLPOLYGONOFFSETPROC, PolygonOffset)                                 \
  X(PFNGLSTENCILFUNCPROC, StencilFunc)                                     \
  X(PFNGLSTENCILOPPROC, StencilOp)                                         \
  X(PFNGLSTENCILMASKPROC, StencilMask)                                     \
  X(PFNGLSTENCILFUNCSEPARATEPROC, StencilFuncSeparate)                     \
  X(PFNGLSTENCILOPSEPARATEPROC, StencilOpSeparate)                         \
  X(PFNGLFINISHPROC, Finish)                                               \
  X(PFNGLFLUSHPROC, Flush)                                                 \
  X(PFNGLREADPIXELSPROC, ReadPixels)                                       \
  X(PFNGLPIXELSTOREIPROC, PixelStorei)                                     \
  X(PFNGLREADBUFFERPROC, ReadBuffer)                                       \
  X(PFNGLDRAWBUFFERSPROC, DrawBuffers)                                     \
  X(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers)                             \
  X(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers)                       \
  X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer)                             \
  X(PFNGLFRAMEBUFFERRENDERBUFFERPROC, FramebufferRenderbuffer)             \
  X(PFNGLFRAMEBUFFERTEXTURE2DPROC, FramebufferTexture2D)                   \
  X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, CheckFramebufferStatus)               \
  X(PFNGLGENRENDERBUFFERSPROC, GenRenderbuffers)                           \
  X(PFNGLDELETERENDERBUFFERSPROC, DeleteRenderbuffers)                     \
  X(PFNGLBINDRENDERBUFFERPROC, BindRenderbuffer)                           \
  X(PFNGLRENDERBUFFERSTORAGEPROC, RenderbufferStorage)                     \
  X(PFNGLGETRENDERBUFFERPARAMETERIVPROC, GetRenderbufferParameteriv)       \
  X(PFNGLGETFRAMEBUFFERATTACHMENTPARAMETERIVPROC,                          \
    GetFramebufferAttachmentParameteriv)                                   \
  X(PFNGLGENBUFFERSPROC, GenBuffers)                                       \
  X(PFNGLDELETEBUFFERSPROC, DeleteBuffers)                                 \
  X(PFNGLBINDBUFFERPROC, BindBuffer)                                       \
  X(PFNGLBUFFERDATAPROC, BufferData)                                       \
  X(PFNGLBUFFERSUBDATAPROC, BufferSubData)                                 \
  X(PFNGLBINDBUFFERBASEPROC, BindBufferBase)                               \
  X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays)                             \
  X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays)                       \
  X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray)                             \
  X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray)             \
  X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer)                     \
  X(PFNGLVERTEXATTRIBDIVISORPROC, VertexAttribDivisor)                     \
  X(PFNGLCREATESHADERPROC, CreateShader)                                   \
  X(PFNGLSHADERSOURCEPROC, ShaderSource)                                   \
  X(PFNGLCOMPILESHADERPROC, CompileShader)                                 \
  X(PFNGLGETSHADERIVPROC, GetShaderiv)                                     \
  X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog)                           \
  X(PFNGLDELETESHADERPROC, DeleteShader)                                   \
  X(PFNGLCREATEPROGRAMPROC, CreateProgram)                                 \
  X(PFNGLATTACHSHADERPROC, AttachShader)                                   \
  X(PFNGLDETACHSHADERPROC, DetachShader)                                   \
  X(PFNGLLINKPROGRAMPROC, LinkProgram)                                     \
  X(PFNGLGETPROGRAMIVPROC, GetProgramiv)                                   \
  X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog)                         \
  X(PFNGLDELETEPROGRAMPROC, DeleteProgram)                                 \
  X(PFNGLUSEPROGRAMPROC, UseProgram)                                       \
  X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation)                       \
  X(PFNGLGETUNIFORMBLOCKINDEXPROC, GetUniformBlockIndex)                   \
  X(PFNGLUNIFORMBLOCKBINDINGPROC, UniformBlockBinding)                     \
  X(PFNGLUNIFORM1IPROC, Uniform1i)                                         \
  X(PFNGLUNIFORM1IVPROC, Uniform1iv)                                       \
  X(PFNGLUNIFORM1FPROC, Uniform1f)                                         \
  X(PFNGLUNIFORM3FVPROC, Uniform3fv)                                       \
  X(PFNGLUNIFORM4FVPROC, Uniform4fv)                                       \
  X(PFNGLUNIFORMMATRIX4FVPROC, UniformMatrix4fv)                           \
  X(PFNGLDRAWARRAYSPROC, DrawArrays)                                       \
  X(PFNGLDRAWELEMENTSPROC, DrawElements)                                   \
  X(PFNGLDRAWELEMENTSINSTANCEDPROC, DrawElementsInstanced)                 \
  X(PFNGLGENQUERIESPROC, GenQueries)                                       \
  X(PFNGLDELETEQUERIESPROC, DeleteQueries)                                 \
  X(PFNGLBEGINQUERYPROC, BeginQuery)                                       \
  X(PFNGLENDQUERYPROC, EndQuery)                                           \
  X(PFNGLGETQUERYOBJECTUI64VPROC, GetQueryObjectui64v)                     \
  X(PFNGLGENTEXTURESPROC, GenTextures)                                     \
  X(PFNGLDELETETEXTURESPROC, DeleteTextures)                               \
  X(PFNGLBINDTEXTUREPROC, BindTexture)                                     \
  X(PFNGLACTIVETEXTUREPROC, ActiveTexture)                                 \
  X(PFNGLTEXPARAMETERIPROC, TexParameteri)                                 \
  X(PFNGLTEXIMAGE2DPROC, TexImage2D)                                       \
  X(PFNGLTEXSTORAGE2DPROC, TexStorage2D)                                   \
  X(PFNGLTEXSTORAGE3DPROC, TexStorage3D)                                   \
  X(PFNGLTEXSUBIMAGE3DPROC, TexSubImage3D)                                 \
  X(PFNGLFRAMEBUFFERTEXTURELAYERPROC, FramebufferTextureLayer)             \
  X(PFNGLCLEARBUFFERFVPROC, ClearBufferfv)                                 \
  X(PFNGLGETTEXIMAGEPROC, GetTexImage)                                     \
  X(PFNGLUNIFORM2FVPROC, Uniform2fv)                                       \
  X(PFNGLTEXSUBIMAGE2DPROC, TexSubImage2D)                                 \
  /* Compute shaders and storage buffers (GPU particles and physics). */   \
  X(PFNGLDISPATCHCOMPUTEPROC, DispatchCompute)                             \
  X(PFNGLMEMORYBARRIERPROC, MemoryBarrier)                                 \
  X(PFNGLGETBUFFERSUBDATAPROC, GetBufferSubData)                           \
  X(PFNGLCOPYBUFFERSUBDATAPROC, CopyBufferSubData)                         \
  X(PFNGLCLEARBUFFERDATAPROC, ClearBufferData)                             \
  X(PFNGLUNIFORM1UIPROC, Uniform1ui)                                       \
  X(PFNGLUNIFORM3FPROC, Uniform3f)                                         \
  X(PFNGLDRAWARRAYSINSTANCEDPROC, DrawArraysInstanced)

struct Functions {
#define FRAMEPLAN_GL_DECLARE(type, name) type name = nullptr;
  FRAMEPLAN_GL_FUNCTIONS(FRAMEPLAN_GL_DECLARE)
#undef FRAMEPLAN_GL_DECLARE
};

// Loads every entry through `platform.get_proc_address`; returns the name ("glXxx") of
// the first one missing, or nullptr when all were found.
const char* load(const Platform& platform, Functions& out);

}  // namespace frameplan::render::gl
