// tinygltf's implementation, compiled here from Debian's header (libtinygltf-dev): the shared
// library Debian ships was built with other settings, and its structures do not match the
// header's. Images are decoded by the renderer's own callback (OpenCV), so stb is left out.
#define TINYGLTF_IMPLEMENTATION

#include <tiny_gltf.h>
