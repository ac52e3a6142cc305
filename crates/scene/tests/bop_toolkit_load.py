"""Loads an artrack dataset with the BOP toolkit's own functions (bop_toolkit_lib on
PYTHONPATH); run by the opt-in test the_bop_toolkit_loads_a_generated_dataset."""
import os
import sys

import numpy as np
from bop_toolkit_lib import inout, misc, pose_error

root = sys.argv[1]
params = inout.load_json(os.path.join(root, "dataset_params.json"))
cam = inout.load_cam_params(os.path.join(root, "camera.json"))
assert cam["K"].shape == (3, 3), cam
models_info = inout.load_json(os.path.join(root, "models", "models_info.json"), keys_to_int=True)
models = {}
for obj_id in params["obj_ids"]:
    model = inout.load_ply(os.path.join(root, params["model_tpath"].format(obj_id=obj_id)))
    assert model["pts"].shape[1] == 3 and model["faces"].shape[1] == 3, obj_id
    diameter = misc.calc_pts_diameter(model["pts"])
    # the PLY rounds to 0.1 um, models_info holds the diameter of the unrounded points
    assert abs(diameter - models_info[obj_id]["diameter"]) < 1e-2, (obj_id, diameter)
    misc.get_symmetry_transformations(models_info[obj_id], 0.01)
    models[obj_id] = model
checked = 0
for scene_id in params["scene_ids"]:
    folder = os.path.join(root, "{:06d}".format(scene_id))
    scene_camera = inout.load_scene_camera(os.path.join(folder, "scene_camera.json"))
    scene_gt = inout.load_scene_gt(os.path.join(folder, "scene_gt.json"))
    scene_gt_info = inout.load_json(os.path.join(folder, "scene_gt_info.json"), keys_to_int=True)
    for im_id, gts in scene_gt.items():
        K = scene_camera[im_id]["cam_K"]
        assert K.shape == (3, 3)
        depth = inout.load_depth(os.path.join(folder, "depth", "{:06d}.png".format(im_id)))
        depth *= scene_camera[im_id]["depth_scale"]
        inout.load_im(os.path.join(folder, "rgb", "{:06d}.png".format(im_id)))
        for gt_id, gt in enumerate(gts):
            info = scene_gt_info[im_id][gt_id]
            name = "{:06d}_{:06d}.png".format(im_id, gt_id)
            visib = inout.load_im(os.path.join(folder, "mask_visib", name)) > 0
            full = inout.load_im(os.path.join(folder, "mask", name)) > 0
            assert visib.sum() == info["px_count_visib"], (scene_id, im_id, gt_id)
            assert np.sum(depth[full] > 0) == info["px_count_valid"], (scene_id, im_id, gt_id)
            R, t = gt["cam_R_m2c"], gt["cam_t_m2c"]
            pts = models[gt["obj_id"]]["pts"]
            assert pose_error.add(R, t, R, t, pts) == 0.0
            shifted = t + np.array([[1.0], [0.0], [0.0]])
            assert abs(pose_error.add(R, shifted, R, t, pts) - 1.0) < 1e-9
            syms = misc.get_symmetry_transformations(models_info[gt["obj_id"]], 0.01)
            assert pose_error.mssd(R, shifted, R, t, pts, syms) <= 1.0 + 1e-9
            checked += 1
print("toolkit ok: {} gt entries".format(checked))
