# Reads a biaxial run's results.xdmf with ParaView's own XDMF reader and checks what a user sees:
# every snapshot, the discs as points with their arrays, the contact network as line cells with
# f_n, f_s and bond_status. Usage: pvpython read_xdmf.py DIR/results.xdmf DISCS SNAPSHOTS
import sys

from paraview.simple import Xdmf3ReaderS, servermanager

path, discs, snapshots = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
reader = Xdmf3ReaderS(FileName=[path])
reader.UpdatePipelineInformation()
times = list(reader.TimestepValues)
if len(times) != snapshots:
    sys.exit(f"expected {snapshots} snapshots, ParaView reads {len(times)}")
reader.UpdatePipeline(times[-1])
data = servermanager.Fetch(reader)
grids = []
it = data.NewIterator()
it.InitTraversal()
while not it.IsDoneWithTraversal():
    grids.append(it.GetCurrentDataObject())
    it.GoToNextItem()
if len(grids) != 2:
    sys.exit(f"expected a disc grid and a contact grid, found {len(grids)} grids")
points, lines = grids
point_arrays = {points.GetPointData().GetArrayName(i) for i in range(points.GetPointData().GetNumberOfArrays())}
cell_arrays = {lines.GetCellData().GetArrayName(i) for i in range(lines.GetCellData().GetNumberOfArrays())}
if points.GetNumberOfPoints() != discs or not {"r", "theta", "omega", "velocity"} <= point_arrays:
    sys.exit(f"disc grid: {points.GetNumberOfPoints()} points, arrays {sorted(point_arrays)}")
if lines.GetNumberOfCells() == 0 or lines.GetCellType(0) not in (3, 4):  # VTK_LINE, VTK_POLY_LINE
    sys.exit("contact grid has no line cells")
if not {"f_n", "f_s", "bond_status"} <= cell_arrays:
    sys.exit(f"contact grid arrays {sorted(cell_arrays)}")
status = lines.GetCellData().GetArray("bond_status").GetRange()
if not (0 <= status[0] <= status[1] <= 4):
    sys.exit(f"bond_status outside 0..4: {status}")
print(f"ParaView reads {len(times)} snapshots, {discs} discs, {lines.GetNumberOfCells()} contacts "
      f"(bond status {status[0]:.0f}..{status[1]:.0f})")
