"""Backend selection: the probe child, ``--arch auto``, and refusal of devices that lack what a
run needs."""
import time

import pytest

from taichi_srsph import backend
from taichi_srsph.probe import CPU_VULKAN, device_type, vulkan_device_from_log


_LOG = """[T 12/17/26 22:52:20.241 3104] [vulkan_device_creator.cpp:pick_physical_device@439] RHI Debug : Found Vulkan Device 0 (llvmpipe (LLVM 15.0.6, 256 bits))
[T 12/17/26 22:52:20.241 3104] [vulkan_device_creator.cpp:pick_physical_device@439] RHI Debug : Found Vulkan Device 1 (NVIDIA H100 80GB HBM3)
[T 12/17/26 22:52:20.241 3104] [vulkan_device_creator.cpp:create_logical_device@517] RHI Debug : Vulkan Device "NVIDIA H100 80GB HBM3" supports Vulkan 0 version 1.3.230
"""


def test_the_chosen_vulkan_device_is_read_from_the_log():
    assert vulkan_device_from_log(_LOG) == "NVIDIA H100 80GB HBM3"  # the chosen one, not the first found
    assert vulkan_device_from_log(_LOG.splitlines()[0]) == "llvmpipe (LLVM 15.0.6, 256 bits)"
    assert vulkan_device_from_log("nothing") is None
    assert device_type("vulkan", "llvmpipe (LLVM 15.0.6, 256 bits)") == "cpu"
    assert device_type("vulkan", "NVIDIA H100 80GB HBM3") == "gpu"
    assert device_type("cuda", "NVIDIA H100 80GB HBM3") == "gpu"
    assert CPU_VULKAN.search("SwiftShader Device (Subzero)")


def test_probe_finds_the_installed_vulkan_driver():
    """With a Vulkan driver installed (CI installs lavapipe) the probe reports it by name."""
    import glob

    if not (glob.glob("/usr/share/vulkan/icd.d/*.json") or glob.glob("/etc/vulkan/icd.d/*.json")):
        pytest.skip("no Vulkan driver installed (apt-get install mesa-vulkan-drivers)")
    dev = backend.device("vulkan")
    assert dev is not None and dev.arch == "vulkan" and dev.name not in ("", "vulkan")
    if CPU_VULKAN.search(dev.name):
        assert dev.kind == "cpu"


def test_probe_without_a_driver_answers_unavailable_quickly(monkeypatch):
    monkeypatch.setenv("VK_ICD_FILENAMES", "/nonexistent/icd.json")
    monkeypatch.setenv("VK_DRIVER_FILES", "/nonexistent/icd.json")
    t = time.perf_counter()
    assert backend._run_probe("vulkan", timeout=60) is None
    assert time.perf_counter() - t < 15.0  # Taichi falls back to cpu at once; the child says so


def test_cli_refuses_a_missing_vulkan_in_one_line(cli, tmp_path):
    out = tmp_path / "run"
    r = cli("scene", "sod", "--arch", "vulkan", "--out", out, env={"VK_ICD_FILENAMES": "/nonexistent/icd.json",
                                                                "VK_DRIVER_FILES": "/nonexistent/icd.json"})
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "vulkan" in lines[0] and "not available" in lines[0], r.stderr
    assert not out.exists()


def _fake_devices(monkeypatch, **devices):
    monkeypatch.setattr(backend, "device", lambda arch, timeout=None: devices.get(arch))


def test_auto_prefers_cuda_then_a_vulkan_gpu_and_never_a_cpu_vulkan(monkeypatch):
    cpu = backend.Device("cpu", "host", "cpu", True, True)
    lavapipe = backend.Device("vulkan", "llvmpipe (LLVM 15.0.6, 256 bits)", "cpu", True, True)
    radeon = backend.Device("vulkan", "AMD Radeon RX 7900", "gpu", False, True)
    h100 = backend.Device("cuda", "NVIDIA H100", "gpu", True, True)
    _fake_devices(monkeypatch, cpu=cpu, vulkan=lavapipe)
    assert backend.resolve_arch("auto") == "cpu"
    assert backend.resolve_arch("vulkan") == "vulkan"  # by name it is used
    _fake_devices(monkeypatch, cpu=cpu, vulkan=radeon)
    assert backend.resolve_arch("auto") == "vulkan"
    _fake_devices(monkeypatch, cpu=cpu, vulkan=radeon, cuda=h100)
    assert backend.resolve_arch("auto") == "cuda"


def test_a_device_without_f64_is_refused_for_f64_runs(monkeypatch):
    radeon = backend.Device("vulkan", "AMD Radeon RX 7900", "gpu", False, False)
    _fake_devices(monkeypatch, cpu=backend.Device("cpu", "host", "cpu", True, True), vulkan=radeon)
    assert backend.select("vulkan", "f32") is radeon  # f32 needs neither f64 nor i64
    with pytest.raises(backend.BackendUnavailable) as err:
        backend.select("vulkan", "f64")
    msg = str(err.value)
    assert "\n" not in msg and "64-bit floats" in msg and "AMD Radeon RX 7900" in msg
    assert backend.needs("vulkan", "f64") == {"f64": True, "i64": True}
    assert backend.needs("cuda", "f64") == {"f64": True}
    assert backend.needs("cuda", "f32") == {}


def test_auto_runs_on_cpu_when_the_only_vulkan_device_is_emulated():
    """On this machine (no CUDA; lavapipe or no Vulkan at all) ``--arch auto`` resolves to cpu."""
    dev = backend.device("vulkan")
    if backend.device("cuda") is not None or (dev is not None and dev.kind == "gpu"):
        pytest.skip("this machine has a real GPU")
    assert backend.resolve_arch("auto") == "cpu"
    assert backend.select("auto", "f64").arch == "cpu"


def test_padded_allocations():
    """Powers of two up to 2¹⁴ slots, exact above (no padding cost for large runs)."""
    from taichi_srsph.state import SMALL, padded

    assert [padded(n) for n in (1, 2, 3, 273, 498, 512, 513, SMALL)] == [1, 2, 4, 512, 512, 512, 1024, SMALL]
    assert padded(SMALL + 1) == SMALL + 1 and padded(10 ** 6) == 10 ** 6


_RUNS = """
import sys
from taichi_srsph import runner
for n in sys.argv[1:]:  # sizes of one shape class: 40 and 48 → 69 and 78 slots, both padded to 128
    runner.run_scene("sod", {"n_left": int(n), "t_end": 0.005, "frames": 2}, quiet=True)
"""


def test_a_second_run_in_one_process_reuses_the_compiled_kernels(tmp_path):
    """Each run starts a fresh Taichi program, so a second run of the same shape class in one
    process finds the first one's kernels in the offline cache instead of compiling its own: the
    cache of a process that ran twice holds as many kernels as that of a process that ran once."""
    import os
    import subprocess
    import sys

    script = tmp_path / "runs.py"
    script.write_text(_RUNS)
    counts = []
    for sizes in (["40"], ["40", "48"]):
        cache = tmp_path / f"cache{len(sizes)}"
        env = {**os.environ, "TI_OFFLINE_CACHE_FILE_PATH": str(cache), "TI_SKIP_VERSION_CHECK": "ON"}
        r = subprocess.run([sys.executable, str(script), *sizes], capture_output=True, text=True, env=env,
                           timeout=300)
        assert r.returncode == 0, r.stderr[-2000:]
        counts.append(len(os.listdir(cache)))
    assert counts[0] > 10 and counts[1] == counts[0], counts
