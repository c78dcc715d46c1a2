import time, subprocess
from froxel.render.renderer import Renderer
from froxel.scene.builtin import load_builtin
r = Renderer(size=(1920,1080))
def run(tech, n, frames=15, tag=""):
    s = SC[n]
    r.technique = tech
    r.draw(s)
    g=[]
    for i in range(frames):
        d = r.draw(s, update_lights=False)
        g.append(d.gpu_times_ms)
    gb = sorted(x.get("gbuffer", 0) for x in g)[frames//2]
    tm = sorted(x.get("tonemap", 0) for x in g)[frames//2]
    clk = subprocess.run(["nvidia-smi","--query-gpu=clocks.sm,power.draw,temperature.gpu","--format=csv,noheader"],capture_output=True,text=True).stdout.strip()
    print(f"{tag:10} {tech:10} {n:6} gbuffer {gb:.3f} tonemap {tm:.3f} | {clk} | cap {r.light_list_capacity} slots", flush=True)
SC = {n: load_builtin("lights", lights=n) for n in (1024, 65536)}
run("tiled", 1024, tag="cold")
run("tiled", 65536, tag="cold")
run("deferred", 65536, frames=10, tag="")
run("tiled", 65536, tag="after")
run("tiled", 1024, tag="after")
time.sleep(3)
run("tiled", 65536, tag="rested")
r.light_list_capacity = 1<<16
run("tiled", 1024, tag="smallcap")
