// The module's docstrings: what help(holocast.render) and the others print. They follow the
// CLI's --help texts (runtime/cli/commands.cpp, reconstruct_command.cpp, stream_command.cpp),
// with Python's types: SI floats (metres, radians, seconds) or the CLI's texts with units.
#pragma once

namespace holocast::python::doc {

inline constexpr const char* kModule = R"(holocast: full-parallax ray-casting holograms with occlusion (Zhang, Tan, Jin 2013).

The library of the holocast command line, numpy in and out:
  Scene.load(path, fit=None, camera=None)   a glTF scene (.gltf or .glb)
  render(scene, ...)                        its hologram, an (H, W) complex64 field
  reconstruct(field, depth, pitch, wavelength, ...)   what a camera focused at depth sees
  encode(field, ...)                        the uint8 levels an SLM takes
  Stream(scene, sinks=[...], ...)           frame after frame, as `holocast stream`
  devices(), slm_profiles()                 `holocast info --json`, `holocast info --slms --json`

Quantities are SI floats (metres, radians, seconds), or the CLI's texts with their unit
("635nm", "0.01deg", "1.5s"). Errors raise ValueError (a bad argument or input file) or
RuntimeError (the device), with the CLI's one-line message. Renders release the GIL and stop
on Ctrl-C (KeyboardInterrupt).)";

inline constexpr const char* kScene = R"(A glTF 2.0 scene (.gltf or .glb) and how it is placed and posed.

Scene.load(path, fit=None, camera=None) imports it. A render or stream of the scene uses its
fit, camera and pose (pose()), and the node offsets set with set_node_offset().)";

inline constexpr const char* kSceneLoad = R"(load(path, fit=None, camera=None) -> Scene

Imports a glTF scene (holocast render SCENE).

path     Scene file (.gltf or .glb)
fit      Scale and move the scene so its bounds sit centred at this distance, a length in
         metres (or "150mm"), and fit the fan's view (--fit; default: as the file places it)
camera   Camera node whose frame is the hologram's (--camera; default: the scene's only camera)

Raises ValueError for a file that cannot be read or is malformed, naming it.)";

inline constexpr const char* kSceneNodes = R"(The default scene's nodes, parents first, as dicts:
index (what set_node_offset takes), name, parent, mesh, camera, light, skin (indices or None),
gltf_index (the node's index in the file), world (4x4, at the pose's time, with the offsets),
offset (4x4, set_node_offset's).)";

inline constexpr const char* kSceneAnimations = R"(The file's animations, as dicts: index, name,
duration_s, channels, playing (whether the pose's selection plays it).)";

inline constexpr const char* kSceneBounds = R"(bounds(pitch=None, wavelength=None) -> (min, max)

The scene's bounds in the hologram frame (spec §1: metres, +z toward the viewer, the scene at
z < 0), as a render would place it: fitted, posed at the pose's time, with the node offsets.
The fit depends on the fan's angle, so on the pitch (default 8 um) and wavelength (635 nm).
(None, None) for a scene without triangles.)";

inline constexpr const char* kScenePose = R"(pose(t, animation=None, loop=False) -> Scene

Poses the scene at time t for what follows (render, bounds, nodes, Stream's first frame) and
returns it, so that holocast.render(scene.pose(1.5)) renders the pose at 1.5 s.

t          Pose the scene at this time, seconds (--time)
animation  Animation to play: name, index, list or "all" (--animation; default None: all when
           they move different nodes, else 0)
loop       Wrap t into the animation's duration (--loop))";

inline constexpr const char* kSetNodeOffset = R"(set_node_offset(node, offset)

An extra transform in the scene's world frame (glTF units, before --fit's placement) applied to
a node and everything under it, on top of the pose: a translation (x, y, z) or a 4x4 matrix;
(0, 0, 0) takes it away. node: a name or an index of nodes. A render uses the offsets set when
it starts (--fit is then computed without them, so that the node moves); a running Stream
takes them before it poses its next frame: an offset set while handling frame n shows from
frame n+2 on (the loop computes frame n+1 meanwhile).)";

inline constexpr const char* kRender = R"(render(scene, size=None, pitch=None, wavelength=635e-9, theta_step=0.01deg, quality="interactive", stride=None, offset=(0, 0), seed=1, phase_field="lattice", backend="auto", device=None, *, slm=None, source="auto", phase_cell="auto", ka=0.2, kd=0.8, kernel="auto", force=False, progress=False, full_output=False)

Compute the hologram of a scene: `holocast render` without the files. Returns the complex field,
an (H, W) complex64 array, row 0 at the top (spec §1), bit for bit the CLI's PREFIX.npy; with
full_output=True, (field, metadata), metadata the dict of PREFIX.json (spec §8, with
field_hash). The scene's fit, camera, pose and node offsets apply.

size         Hologram samples, (W, H) or "WxH" (default: the slm's, else (1920, 1080), the HEO 1080P)
pitch        SLM pixel pitch, a length in metres (default: the slm's, else 8e-6)
wavelength   Laser wavelength, a length in metres (default 635e-9)
theta_step   Angular step of the ray fan, an angle in radians (default 0.01 deg, the paper's)
quality      full (stride 1) | balanced (3) | interactive (10, default) | preview (25)
stride       Cast every s-th ray per axis (overrides quality)
offset       Stride offset (A, B) with 0 <= A, B < stride (default (0, 0))
seed         Seed of the random phase (default 1)
phase_field  lattice (surface-fixed random phase, default) | zero (analytic checks)
backend      auto (default: vulkan on a GPU, else fast-cpu) | vulkan | fast-cpu (exact CPU fast
             path) | cpu (double-precision reference)
device       Vulkan device by name substring or index (holocast.devices())
slm          SLM profile, a built-in name (holocast.slm_profiles()) or a profile JSON: sets size
             and pitch
source       Where a ray's point source sits: hit (the hit point, the paper's) | cell (the centre
             of the lattice cell hit: images at sparse fans) | auto (cell when strided, default)
phase_cell   Cell size of the random-phase lattice, a length in metres, or "auto" (hit: the
             pitch; cell: the strided fan's hit spacing at the scene's distance)
ka, kd       Ambient and diffuse reflection constants (default 0.2, 0.8)
kernel       Vulkan hologram kernel: auto | per-ray | coherent | plain
force        Start even when the estimate says the render takes over an hour
progress     Draw the CLI's progress bar on stderr (when it is a terminal)
full_output  Return (field, metadata) instead of the field

The GIL is released while it runs; Ctrl-C stops it (KeyboardInterrupt) within a tile of the
CPU paths or a dispatch of the Vulkan kernels. Raises ValueError with the CLI's message for a
bad argument (e.g. "--quality: fast not in {full,balanced,interactive,preview}") and
RuntimeError for a device failure.)";

inline constexpr const char* kReconstruct = R"(reconstruct(field, depth, pitch, wavelength, pupil=None, eye=(0, 0), *, propagation="auto", device=None, dtype=numpy.float32)

What a camera focused at a depth sees through a pupil on the hologram (numerical
reconstruction by band-limited angular-spectrum propagation): `holocast reconstruct` without
the tone mapping. Returns |U|^2 on the hologram's grid, an (H, W) array of dtype (float32 by
default, or float64: the CLI's values before its tone map, tone_map()); for several depths an
(N, H, W) stack.

field        The hologram, an (H, W) complex array (render's)
depth        Focus distance in front of the hologram, a length in metres, or a list of them
pitch        The field's sample pitch, metres
wavelength   Its wavelength, metres
pupil        Pupil radius, a length (default None: the whole aperture)
eye          Pupil centre (x, y) on the hologram, lengths (default (0, 0))
propagation  vulkan (VkFFT, double) | cpu (KISS FFT) | auto (default: vulkan on a GPU, else cpu)
device       Vulkan device by name substring or index)";

inline constexpr const char* kToneMap = R"(tone_map(intensity, white=None, percentile=99.5) -> uint8 array

The CLI's tone mapping of reconstructions (holocast reconstruct's PNGs): a pixel shows
255 * min(1, I / white)^(1/2.2), with one white for all the images given (an (H, W) image or an
(N, H, W) stack): the percentile of all their pixels unless white is given. For float64
intensities (reconstruct(..., dtype=numpy.float64)) it is the CLI's PNG bit for bit.)";

inline constexpr const char* kEncode = R"(encode(field, slm=None, lut=None, correction=None, correction_2pi=None, blaze=None, lens=None, packing=None, *, pitch=None, wavelength=None) -> uint8 array

The levels the SLM takes for a complex field. Without options: spec §7's 8-bit kinoform,
round(256 wrap(arg H) / 2 pi) mod 256, bit for bit the CLI's PREFIX.png, (H, W). With them, the
SLM encoding of `holocast stream` (cgh/slm_encoding.h): (H, W) for gray8, (FH, FW, 3) for the
packings of three channels.

slm             SLM profile, a built-in name or a profile JSON: sets levels and packing
lut             Phase-to-level table of the SLM at this wavelength (.csv, .json, .lut, .blt, .txt)
correction      Flatness (wavefront) correction image, added to the phase (.png, .bmp)
correction_2pi  Correction image level meaning 2 pi (default: its full range)
blaze           Blazed grating carrier: fx or (fx, fy) in cycles per pixel, or the CLI's text
                ("0.5deg,0deg")
lens            Lens phase carrier of this focal length, a length in metres
packing         gray8 | rgb10 | rg16 | bitplane[:B] | plm (default: the slm's, else gray8)
pitch           The field's pitch, metres (default: the slm's, else 8e-6): for lens and angles
wavelength      Its wavelength, metres (default 635e-9))";

inline constexpr const char* kDevices = R"(devices() -> list of dict

The Vulkan devices and their limits, as `holocast info --json`: index, name, type, api_version,
driver_version, ..., fp64, hologram_precision, usable. Raises RuntimeError without a Vulkan
loader or driver.)";

inline constexpr const char* kSlmProfiles = R"(slm_profiles() -> list of dict

The built-in SLM profiles (slm=NAME), as `holocast info --slms --json`: name, vendor, model,
resolution_px, pitch_m, phase_levels, packing, refresh_hz, wavelength_m.)";

inline constexpr const char* kShippedScene = R"(shipped_scene(file) -> str

The path of a scene holocast ships (pyramids.gltf, Fox.glb, CesiumMan.glb): from
$HOLOCAST_DATA_DIR/scenes, else the install's share/holocast/scenes. Raises ValueError naming
where it looked.)";

inline constexpr const char* kStream = R"(Stream(scene, sinks=[], *, frames=None, fps=None, duration=None, target_fps=None, max_stride=None, hold=None, allow_primary=False, **options)

Stream holograms of a scene, frame after frame, to sinks (`holocast stream`): a context manager
and an iterator of (info, levels), one per frame, in order. levels is a read-only uint8 array,
what the sinks get: (H, W), or (FH, FW, 3) for packings of three channels. info is a dict:
index, time_s, stride, offset, accumulated, computed, late, xxh3 (the hash `holocast record`
writes), times_s (animate, upload, hologram, encode, sinks, frame).

The loop runs on a thread of its own, paced by the Python loop: it computes frame n+1 while
Python handles frame n, and poses frame n+2 once Python asks for the next frame. So what the
Python loop does with frame n (scene.set_node_offset, say) shows from frame n+2 on, every time;
meanwhile it may hand the levels to its own SLM code.

sinks       display[:MONITOR] | usb:dlpc900[:SERIAL] | files:DIR | null (every frame goes to
            each; none: the frames only come here)
frames      Frames to stream (default: until duration, close() or the end of the with block)
fps         Fixed-step clock at this frame rate (default: the wall clock); record uses 30
duration    Scene time to stream, seconds
target_fps  Adapt the stride to hold this frame rate on this device
max_stride  The sparsest stride target_fps may choose
hold        Keep the last frame on the sinks this long before closing, seconds
allow_primary  Let the display sink cover the primary monitor
options     render()'s hologram options (size, pitch, wavelength, theta_step, quality, stride,
            seed, phase_field, phase_cell, source, ka, kd, backend, device, kernel, slm) and the
            SLM encoding's (lut, correction, correction_2pi, blaze, lens, packing, planes:
            repeat | cycle). backend: auto | vulkan | fast-cpu.

Leaving the with block (or close()) stops the stream and closes the sinks (a files sink writes
its manifest.json). Ctrl-C while waiting for a frame stops it and raises KeyboardInterrupt.)";

}  // namespace holocast::python::doc
