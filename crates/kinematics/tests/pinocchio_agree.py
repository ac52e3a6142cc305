"""Pinocchio's side of the opt-in agreement test (tests/ros_descriptions.rs).

Reads a JSON file written by the Rust test: a URDF path, the joints that move (name, the raw
state column that drives them, the mimic multiplier), the link names, and per state our
world_from_link of every link, every link's world frame Jacobian and the spatial Jacobian's
twists. Computes the same with Pinocchio (mimic joints loaded as independent joints and set to
their mimic values) and prints one JSON object: the largest absolute difference of each kind.
"""

import json
import sys

import numpy as np
import pinocchio as pin


def main() -> None:
    case = json.load(open(sys.argv[1]))
    model = pin.buildModelFromUrdf(case["urdf"])
    data = model.createData()
    joints = {j["name"]: j for j in case["joints"]}
    n_state = case["state_columns"]
    worst = {"fk": 0.0, "frame_jacobian": 0.0, "spatial_jacobian": 0.0}
    for sample in case["samples"]:
        values = sample["joint_values"]
        q = pin.neutral(model)
        # nv x n_state: Pinocchio's velocity columns in our state columns.
        to_state = np.zeros((model.nv, n_state))
        for jid in range(1, model.njoints):
            name = model.names[jid]
            jm = model.joints[jid]
            if name not in joints:
                raise SystemExit(f"Pinocchio joint {name} is not one of ours")
            v = values[name]
            if jm.nq == 2:  # continuous: cos, sin
                q[jm.idx_q] = np.cos(v)
                q[jm.idx_q + 1] = np.sin(v)
            elif jm.nq == 1:
                q[jm.idx_q] = v
            else:
                raise SystemExit(f"joint {name} has nq = {jm.nq}")
            to_state[jm.idx_v, joints[name]["state_column"]] = joints[name]["multiplier"]
        pin.forwardKinematics(model, data, q)
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        for link, ours_pose, ours_jac in zip(
            case["links"], sample["world_from_link"], sample["frame_jacobians"]
        ):
            fid = model.getFrameId(link, pin.BODY)
            if fid >= model.nframes:
                raise SystemExit(f"Pinocchio has no body frame {link}")
            theirs = data.oMf[fid].homogeneous
            worst["fk"] = max(worst["fk"], float(np.abs(theirs - np.array(ours_pose)).max()))
            j = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED) @ to_state
            worst["frame_jacobian"] = max(
                worst["frame_jacobian"], float(np.abs(j - np.array(ours_jac)).max())
            )
        twists = np.array(sample["twists"])  # 6 x (moving joints), column per joint below
        for c, name in enumerate(case["twist_joints"]):
            jm = model.joints[model.getJointId(name)]
            theirs = data.J[:, jm.idx_v] * joints[name]["multiplier"]
            worst["spatial_jacobian"] = max(
                worst["spatial_jacobian"], float(np.abs(theirs - twists[:, c]).max())
            )
    print(json.dumps(worst))


if __name__ == "__main__":
    main()
