#!/usr/bin/env python3
"""mkvar.py NAME SHADER[,SHADER] FILE 'old' 'new' [FILE 'old' 'new' ...]: a scratch shader variant
(a copy of /work/wt-cpuhost4/shaders with the edits, compiled by glslangValidator)."""
import os, shutil, subprocess, sys
name, shaders = sys.argv[1], sys.argv[2].split(',')
src = f"/tmp/cpuhost4/src/{name}"
shutil.rmtree(src, ignore_errors=True)
shutil.copytree("/work/wt-cpuhost4/shaders", src)
args = sys.argv[3:]
for i in range(0, len(args), 3):
    f, old, new = args[i:i + 3]
    p = f"{src}/{f}"
    s = open(p).read()
    assert old in s, (f, old)
    open(p, "w").write(s.replace(old, new, 1))
out = f"/tmp/cpuhost4/spv/{name}"
shutil.rmtree(out, ignore_errors=True)
os.makedirs(out, exist_ok=True)
for sh in shaders:
    ident = "kSpv_" + sh.replace(".", "_")
    subprocess.run(["glslangValidator", "--quiet", "--target-env", "vulkan1.3", "-I" + src,
                    "-o", f"{out}/{ident}.spv", f"{src}/{sh}"], check=True)
print("ok", name)
