// Procedural textures of the world's surfaces, for the stereo cameras.
//
// MuJoCo's builtin textures (a checker, random marks) give a VO either
// edges without corners or a grid that repeats: a feature matches its
// neighbour. These textures are generated instead, deterministically from a
// seed (gvo::Rng streams, OpenCV drawing), as PNG files that the MJCF loads
// (MuJoCo 2.2.2 <texture file=...>):
//   pavement    asphalt: grey value noise over four octaves (0.1 m to 4 m),
//               aggregate speckles (1-4 cm), cracks, patches and stains;
//   grass       green noise, 20k short blades, clover and daisy blobs, bare spots;
//   snow_grass  bright snow with low-frequency drifts, footprints, tyre
//               ruts and grass tufts poking through (little contrast, as snow has);
//   facade      a cube texture (one image per box face): render, panel seams,
//               a grid of windows whose frames, glass and blinds all differ.
//   foliage     (scene elements only) leaf clusters on dark shade, for trees and forest.
//   horizon     the world's edge (a cube texture on four visual-only walls
//               around the ground): hills, a tree line and far roofs against a pale sky.
// Each ground texture spans ground_tile_m on the ground (texuniform) and is
// mipmapped by MuJoCo, so it neither aliases at 30 m nor repeats within a
// tile; there is no periodic pattern inside a texture.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace gvo::sim {

struct WorldTextureOptions {
  int ground_px = 1024;          // ground texture size (square)
  double ground_tile_m = 16.0;   // ground covered by one texture
  int facade_px = 1024;          // facade texture size (square)
  bool IsValid(std::string* why) const;
};

struct WorldTexture {
  std::string name;   // pavement, grass, snow_grass, facade, horizon
  std::string file;   // file name in the MJCF folder, e.g. tex_pavement.png
  std::string png;    // the PNG bytes (8-bit RGB)
};

// The five textures, the same bytes for the same seed and options.
std::vector<WorldTexture> MakeWorldTextures(uint64_t seed, const WorldTextureOptions& options = WorldTextureOptions{});

// Foliage for the scene elements' trees and forest edge (sim/scene_elements.h), a cube
// texture: dark shade, leaf clusters lit more towards the top, specks of sky.
WorldTexture MakeFoliageTexture(uint64_t seed, int px = 512);

// A country road's asphalt for the scene's road (sim/scene_elements.h, road_surface asphalt),
// px square over tile_m: a dense-graded surface whose aggregate (stones of 2 to 8 mm, lighter
// and darker than the binder) is resolved down to a few millimetres, with little structure at
// the decimetre to metre scale (faint mottling, a few patches): near the camera it is a fine
// grain that changes as it is seen closer, further away an even grey.
WorldTexture MakeAsphaltTexture(uint64_t seed, int px, double tile_m);

// A verge's uncut grass for the scene's verges (sim/scene_elements.h, verge_sward_width_m), px
// square over tile_m (at most 50 m): tufts of 4 to 12 cm, 150 a square metre, each a fan of 4
// to 9 strokes 1.2 cm wide (rounded to whole texels: 2, 1.6 cm, at 1024 px over 8 m), each
// tuft a grey of its own, over dark shade mottled at the decimetre scale. The contrast lies at the tufts' scale so
// that it outlasts MuJoCo's isotropic mipmaps on ground seen at a glancing angle (the world's
// grass, 1.6 cm blades over 16 m, averages out to its mean there): the high-contrast grain of
// a sunlit verge 5 to 8 m from the KITTI camera.
WorldTexture MakeSwardTexture(uint64_t seed, int px, double tile_m);

}  // namespace gvo::sim
