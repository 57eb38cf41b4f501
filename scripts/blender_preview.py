"""Renders one mmsim VDB frame with Blender's Cycles, headless; run by scripts/render_preview.sh:

    blender -b --factory-startup --python scripts/blender_preview.py -- FRAME.vdb OUT.png
        [--bounds XMIN YMIN ZMIN XMAX YMAX ZMAX] [--colour GRID] [--look surface|volume]
        [--rest-density RHO] [--size W H] [--samples N] [--box X0 Y0 Z0 X1 Y1 Z1 MODE]...

The density grid (kg/m^3) gives the shape: with --look surface, a mesh at half the rest density
(Blender's Volume to Mesh modifier, OpenVDB's volume-to-mesh underneath); with --look volume, a
dense volume, which is what carries a colour grid (--colour phase_solid, concentration_<m>,
temperature) through the shader's attribute lookup. The camera and lights are placed from
--bounds (the scene's extent over the frames chosen, so all frames share one view), the
scene's y axis up, onto a grey floor.
"""
import argparse
import math
import sys

import bpy
from mathutils import Vector

# Solid/liquid and material colours a viewer reads at a glance: butter yellow when solid, its
# melt orange; for concentrations a blue-to-red ramp; temperature dark red to yellow.
RAMPS = {
    "phase_solid": [(0.0, (0.85, 0.35, 0.05)), (1.0, (0.95, 0.85, 0.45))],
    "temperature": [(0.0, (0.25, 0.02, 0.02)), (1.0, (1.0, 0.85, 0.2))],
    "concentration": [(0.0, (0.1, 0.3, 0.9)), (1.0, (0.9, 0.2, 0.1))],
}
SURFACE = (0.25, 0.45, 0.85)  # what --look surface is painted with, unless --surface-colour


def args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    ap = argparse.ArgumentParser()
    ap.add_argument("vdb")
    ap.add_argument("png")
    ap.add_argument("--bounds", type=float, nargs=6)
    ap.add_argument("--colour")
    ap.add_argument("--colour-range", type=float, nargs=2, default=(0.0, 1.0))
    ap.add_argument("--look", choices=["surface", "volume"], default="surface")
    ap.add_argument("--surface-colour", type=float, nargs=3, default=SURFACE)
    ap.add_argument("--rest-density", type=float, default=1000.0)
    ap.add_argument("--size", type=int, nargs=2, default=(640, 360))
    ap.add_argument("--samples", type=int, default=32)
    ap.add_argument("--box", nargs=7, action="append", default=[],
                    metavar=("XMIN", "YMIN", "ZMIN", "XMAX", "YMAX", "ZMAX", "MODE"),
                    help="a box boundary: MODE solid (drawn whole) or container (its floor and edges)")
    return ap.parse_args(argv)


def to_blender(x, y, z):
    """The solver's y-up metres to Blender's z-up."""
    return Vector((x, -z, y))


def import_volume(path):
    bpy.ops.object.volume_import(filepath=path, align="WORLD", location=(0, 0, 0))
    vol = bpy.context.selected_objects[0]
    vol.rotation_euler = (math.pi / 2, 0, 0)  # y up -> z up
    return vol


def surface_material(name, colour, roughness):
    m = bpy.data.materials.new(name)
    m.use_nodes = True
    nodes = m.node_tree.nodes
    for n in list(nodes):
        nodes.remove(n)
    bsdf = nodes.new("ShaderNodeBsdfPrincipled")
    bsdf.inputs["Base Color"].default_value = (*colour, 1)
    bsdf.inputs["Roughness"].default_value = roughness
    out = nodes.new("ShaderNodeOutputMaterial")
    m.node_tree.links.new(bsdf.outputs["BSDF"], out.inputs["Surface"])
    return m


def volume_material(o, rest_density):
    """Principled Volume: opaque where the density passes a fifth of the rest density,
    coloured by the colour grid through a ramp."""
    m = bpy.data.materials.new("volume")
    m.use_nodes = True
    nodes, links = m.node_tree.nodes, m.node_tree.links
    for n in list(nodes):
        nodes.remove(n)
    out = nodes.new("ShaderNodeOutputMaterial")
    pv = nodes.new("ShaderNodeVolumePrincipled")
    links.new(pv.outputs["Volume"], out.inputs["Volume"])
    dens = nodes.new("ShaderNodeAttribute")
    dens.attribute_name = "density"
    scale = nodes.new("ShaderNodeMath")
    scale.operation = "MULTIPLY"
    scale.inputs[1].default_value = 4000.0 / rest_density  # opaque within a voxel or two
    links.new(dens.outputs["Fac"], scale.inputs[0])
    links.new(scale.outputs["Value"], pv.inputs["Density"])
    if o.colour:
        attr = nodes.new("ShaderNodeAttribute")
        attr.attribute_name = o.colour
        lo, hi = o.colour_range
        norm = nodes.new("ShaderNodeMapRange")
        norm.inputs["From Min"].default_value = lo
        norm.inputs["From Max"].default_value = hi
        links.new(attr.outputs["Fac"], norm.inputs["Value"])
        ramp = nodes.new("ShaderNodeValToRGB")
        key = next((k for k in RAMPS if o.colour.startswith(k)), "concentration")
        (p0, c0), (p1, c1) = RAMPS[key]
        ramp.color_ramp.elements[0].position, ramp.color_ramp.elements[0].color = p0, (*c0, 1)
        ramp.color_ramp.elements[1].position, ramp.color_ramp.elements[1].color = p1, (*c1, 1)
        links.new(norm.outputs["Result"], ramp.inputs["Fac"])
        links.new(ramp.outputs["Color"], pv.inputs["Color"])
        links.new(ramp.outputs["Color"], pv.inputs["Absorption Color"])  # no tint where thin
    else:
        pv.inputs["Color"].default_value = (*o.surface_colour, 1)
        pv.inputs["Absorption Color"].default_value = (*o.surface_colour, 1)
    return m


def box_corners(b):
    lo, hi = to_blender(*map(float, b[:3])), to_blender(*map(float, b[3:6]))
    return Vector(map(min, lo, hi)), Vector(map(max, lo, hi))


def add_box(b, steel):
    """A box boundary: a solid one whole (the pan, the plate); a container as its floor and a
    thin frame along its edges, so that the walls do not hide what is inside."""
    lo, hi = box_corners(b)
    if b[6] == "container":
        lo.z -= 0.004
        bpy.ops.mesh.primitive_cube_add(location=(lo + hi) / 2)
        frame = bpy.context.object
        frame.scale = (hi - lo) / 2
        wire = frame.modifiers.new("edges", "WIREFRAME")
        wire.thickness = 0.006 * max(hi - lo)
        wire.use_relative_offset = False
        frame.data.materials.append(steel)
        hi.z = lo.z + 0.004
    bpy.ops.mesh.primitive_cube_add(location=(lo + hi) / 2)
    box = bpy.context.object
    box.scale = (hi - lo) / 2
    box.data.materials.append(steel)


def main():
    o = args()
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    vol = import_volume(o.vdb)
    if o.look == "surface":
        mesh = bpy.data.objects.new("surface", bpy.data.meshes.new("surface"))
        scene.collection.objects.link(mesh)
        mod = mesh.modifiers.new("surface", "VOLUME_TO_MESH")
        mod.object = vol
        mod.grid_name = "density"
        mod.threshold = 0.5 * o.rest_density
        mod.resolution_mode = "GRID"
        mod.use_smooth_shade = True
        mesh.data.materials.append(surface_material("surface", o.surface_colour, 0.35))
        vol.hide_render = True
    else:
        vol.data.materials.append(volume_material(o, o.rest_density))

    lo = to_blender(*o.bounds[:3]) if o.bounds else Vector((-0.5, -0.5, 0))
    hi = to_blender(*o.bounds[3:]) if o.bounds else Vector((0.5, 0.5, 0.5))
    lo, hi = Vector(map(min, lo, hi)), Vector(map(max, lo, hi))
    centre, extent = (lo + hi) / 2, (hi - lo)
    size = max(extent.x, extent.y, extent.z, 1e-3)

    steel = surface_material("boundary", (0.35, 0.36, 0.38), 0.3)
    steel.node_tree.nodes["Principled BSDF"].inputs["Metallic"].default_value = 0.8
    for b in o.box:
        add_box(b, steel)

    floor_z = min([lo.z] + [box_corners(b)[0].z - 0.004 for b in o.box]) - 0.002 * size
    bpy.ops.mesh.primitive_plane_add(size=size * 8, location=(centre.x, centre.y, floor_z))
    floor = bpy.context.object
    floor.data.materials.append(surface_material("floor", (0.55, 0.55, 0.55), 0.8))

    # A three-quarter view from the front (-y in Blender) and above, framing the bounds.
    cam_data = bpy.data.cameras.new("camera")
    cam_data.lens = 50
    cam = bpy.data.objects.new("camera", cam_data)
    scene.collection.objects.link(cam)
    direction = Vector((0.55, -1.0, 0.6)).normalized()
    half_height = math.atan(0.5 * cam_data.sensor_width * o.size[1] / o.size[0] / cam_data.lens)
    cam.location = centre + direction * 1.1 * (extent.length / 2) / math.tan(half_height)
    cam.rotation_euler = (centre - cam.location).to_track_quat("-Z", "Y").to_euler()
    scene.camera = cam

    sun_data = bpy.data.lights.new("sun", "SUN")
    sun_data.energy = 3.0
    sun_data.angle = math.radians(10)
    sun = bpy.data.objects.new("sun", sun_data)
    sun.rotation_euler = (math.radians(40), math.radians(15), math.radians(30))
    scene.collection.objects.link(sun)
    world = bpy.data.worlds.new("world")
    world.use_nodes = True
    background = world.node_tree.nodes.get("Background") or world.node_tree.nodes.new("ShaderNodeBackground")
    background.inputs["Color"].default_value = (0.8, 0.85, 0.9, 1)
    background.inputs["Strength"].default_value = 0.6
    wout = world.node_tree.nodes.get("World Output") or world.node_tree.nodes.new("ShaderNodeOutputWorld")
    world.node_tree.links.new(background.outputs["Background"], wout.inputs["Surface"])
    scene.world = world

    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = o.samples
    scene.cycles.use_denoising = False  # Debian's Blender has no OpenImageDenoise
    scene.cycles.volume_step_rate = 2.0
    scene.render.resolution_x, scene.render.resolution_y = o.size
    scene.render.resolution_percentage = 100
    scene.render.film_transparent = False
    scene.render.image_settings.file_format = "PNG"
    scene.render.filepath = o.png
    bpy.ops.render.render(write_still=True)


main()
