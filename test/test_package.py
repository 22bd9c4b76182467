"""The package builds both ways: ament_python metadata for colcon, config found when pip-installed."""
import configparser
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

from kite_sim_ros.paths import config_dir

ROOT = Path(__file__).resolve().parent.parent


# the rosdep key of each third-party module the package imports (rosdistro rosdep/python.yaml)
ROSDEP_KEYS = {"numpy": "python3-numpy", "scipy": "python3-scipy", "yaml": "python3-yaml",
               "numba": "python3-numba", "matplotlib": "python3-matplotlib",
               "tqdm": "python3-tqdm", "rosbags": "python3-rosbags-pip"}
# no rosdep key exists: package.xml says to pip install them (by their PyPI names)
PIP_ONLY = {"mcap": "mcap", "assimulo": "assimulo-testing",
            "foxglove": "foxglove-sdk", "gymnasium": "gymnasium", "dask": "dask",
            "distributed": "distributed", "pyarrow": "pyarrow"}


def _imported_modules():
    """Top-level names of every module the package imports (statically)."""
    import ast
    names = set()
    for path in (ROOT / "kite_sim_ros").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                names |= {a.name.split(".")[0] for a in node.names}
            elif isinstance(node, ast.ImportFrom) and node.level == 0:
                names.add(node.module.split(".")[0])
    return names - set(sys.stdlib_module_names) - {"kite_sim_ros"}


def test_package_xml_declares_everything_the_package_needs_to_run():
    # before: numpy, scipy and yaml only; a rosdep-installed workspace built and did not run
    from kite_sim_ros.io.messages import AUTOPILOT_TOPICS, STATIC_TOPIC_TYPES, TOPIC_TYPES
    root = ET.parse(ROOT / "package.xml").getroot()
    assert root.get("format") == "3" and root.findtext("name") == "kite_sim_ros"
    assert root.find("export/build_type").text == "ament_python"
    depends = {e.text for e in root.findall("exec_depend")}
    text = (ROOT / "package.xml").read_text()
    for module in _imported_modules():
        if module in PIP_ONLY:
            assert f" {PIP_ONLY[module]}" in text.split("PIP ONLY")[1], module
        else:
            assert ROSDEP_KEYS.get(module, module) in depends, module   # a ROS package: itself
    # message packages imported by name (the topic table's types)
    types = {**TOPIC_TYPES, **STATIC_TOPIC_TYPES, **AUTOPILOT_TOPICS}.values()
    assert {t.split("/")[0] for t in types} <= depends
    assert {"python3-pytest", "python3-hypothesis"} <= {e.text for e in root.findall("test_depend")}


def test_colcon_finds_the_executables_and_the_resource_marker():
    cfg = configparser.ConfigParser()
    cfg.read(ROOT / "setup.cfg")
    assert cfg["develop"]["script_dir"] == "$base/lib/kite_sim_ros"
    assert cfg["install"]["install_scripts"] == "$base/lib/kite_sim_ros"
    assert (ROOT / "resource" / "kite_sim_ros").is_file()


def test_config_directory_is_found_and_holds_both_kites():
    kites = config_dir() / "kites"
    shipped = {"ap2.yaml", "ap2_thesis.yaml", "ap2_thesis.txt", "sgs136.yaml", "sgs136.txt"}
    assert shipped <= {p.name for p in kites.iterdir()}


def _tracked_text_files():
    import subprocess
    names = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True)
    files = names.stdout.split() if names.returncode == 0 else []
    for name in files:
        path = ROOT / name
        if path.suffix in {".py", ".md", ".yaml", ".sh", ".cfg", ".xml", ".txt"} or path.name == "Makefile":
            yield name, path.read_text(errors="replace")


def test_the_repository_carries_its_own_docs_and_every_section_reference_exists():
    import re
    sections = {doc: set(re.findall(r"^## (\d+)\.", (ROOT / "docs" / f"{doc}.md").read_text(), re.M))
                for doc in ("model", "design")}
    outside = "../" + "shared"                # the seed's folder beside the repository
    seen = 0
    for name, text in _tracked_text_files():
        assert outside not in text, f"{name} names {outside}"
        for doc, number in re.findall(r"docs/(model|design)\.md (?:§|section )(\d+)", text):
            assert number in sections[doc], f"{name}: docs/{doc}.md has no §{number}"
            seen += 1
        for doc in re.findall(r"docs/([\w-]+\.(?:md|png))", text):
            assert (ROOT / "docs" / doc).exists(), f"{name} cites docs/{doc}, which is not there"
    assert seen > 50           # the code cites the documents throughout
