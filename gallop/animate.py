"""An animation of one optimised stride, rendered headless by MuJoCo (GIF).

The stored trajectory is played back kinematically (the transcription's interpolants
between nodes: gallop.simulate.Reference) on the MuJoCo model of gallop.simulate, in
slow motion, with a camera that follows the trunk from the side. Rendering needs an
OpenGL context without a display: MuJoCo's EGL backend (`MUJOCO_GL=egl`, Debian's
libegl1 and libgl1-mesa-dri: Mesa's llvmpipe on a machine without a GPU), set here
unless the caller chose another.

Public names: render_stride, write_gif.
"""

import os

import numpy as np

os.environ.setdefault("MUJOCO_GL", "egl")

def render_stride(robot, sol, config, frames=48, size=(240, 360)):
    """(frames, height, width, 3) uint8 images of one stride of `sol`."""
    import mujoco

    from gallop.simulate import Reference, mjcf, to_mujoco_state

    model = mujoco.MjModel.from_xml_string(mjcf(robot, config["bounds"]["friction"], visual=True))
    data = mujoco.MjData(model)
    ref = Reference(sol)
    camera = mujoco.MjvCamera()
    camera.distance, camera.elevation, camera.azimuth = 1.2, -10.0, 90.0
    images = []
    with mujoco.Renderer(model, *size) as renderer:
        for time in np.linspace(0.0, ref.period, frames, endpoint=False):
            r = ref.at(time)
            data.qpos[:], data.qvel[:] = to_mujoco_state(r["q"], r["v"])
            mujoco.mj_forward(model, data)
            camera.lookat[:] = [r["q"][0], 0.0, 0.2]
            renderer.update_scene(data, camera)
            images.append(renderer.render().copy())
    return np.array(images)


def write_gif(images, path, seconds, note=None):
    """GIF of `images` lasting `seconds` per loop, written atomically; with `note` and
    no images, one frame that shows the note."""
    from PIL import Image, ImageDraw

    from gallop.storage import atomic_path

    if images is None:
        frame = Image.new("RGB", (360, 240), (200, 200, 200))
        ImageDraw.Draw(frame).text((10, 110), note, fill=(0, 0, 0))
        frames = [frame]
    else:
        frames = [Image.fromarray(im) for im in images]
    with atomic_path(path) as tmp:
        frames[0].save(tmp, format="GIF", save_all=True, append_images=frames[1:],
                       duration=max(20, round(1000 * seconds / len(frames))), loop=0)
