"""Write the model and a trajectory CSV that the C++ example reads (a biped17 walk of jacomp's).

python write_inputs.py OUTPUT_DIR
"""

import sys
from pathlib import Path

import jacomp
from jacomp.trajectory.database import open_database
from jacomp.trajectory.files import read_trajectory, write_trajectory

out = Path(sys.argv[1])
out.mkdir(parents=True, exist_ok=True)
robot = jacomp.load_robot("biped17")
robot.model.saveToText(str(out / "biped17.txt"))
walk = open_database("biped17").root / "forward-2cm.npz"
write_trajectory(read_trajectory(walk, robot=robot), out / "biped17-forward-2cm.csv")
print(out / "biped17.txt", out / "biped17-forward-2cm.csv")
