"""Loads frame i of a `roverloop record` sequence with OpenCV and NumPy. Usage: load_sequence.py DIR [i]"""
import sys, cv2, numpy as np
seq, i = sys.argv[1], int(sys.argv[2]) if len(sys.argv) > 2 else 1
cam = cv2.FileStorage(f"{seq}/camera.yaml", cv2.FILE_STORAGE_READ)
K = cam.getNode("camera_matrix").mat()                        # 3x3; distortion_coefficients too
pose = np.loadtxt(f"{seq}/poses.txt")[i]                      # t tx ty tz qx qy qz qw, camera in world
rgb = cv2.imread(f"{seq}/frames/{i:06d}.png")                 # BGR, 8 bit
depth = cv2.imread(f"{seq}/depth/{i:06d}.png", cv2.IMREAD_UNCHANGED) / 1000.0  # metres, 0 = none
ids = cv2.imread(f"{seq}/instances/{i:06d}.png", cv2.IMREAD_UNCHANGED)        # 0 terrain, rocks 1..n
flow = cv2.readOpticalFlow(f"{seq}/flow/{i:06d}.flo")         # at frame i-1's pixels: pos(i) - pos(i-1)
valid = cv2.imread(f"{seq}/flow_valid/{i:06d}.png", cv2.IMREAD_UNCHANGED) > 0
print(f"fx {K[0, 0]:.1f}  t {pose[0]:.3f} s  rocks in view {len(np.unique(ids[(ids > 0) & (ids < 60000)]))}"
      f"  mean depth {depth[depth > 0].mean():.2f} m  mean |flow| {np.linalg.norm(flow[valid], axis=1).mean():.2f} px")
