"""The package builds both ways: ament_python metadata for colcon, config found when pip-installed."""
import configparser
import xml.etree.ElementTree as ET
from pathlib import Path

from kite_sim_ros.paths import config_dir

ROOT = Path(__file__).resolve().parent.parent


def test_package_xml_is_format_3_ament_python_with_the_runtime_dependencies():
    root = ET.parse(ROOT / "package.xml").getroot()
    assert root.get("format") == "3" and root.findtext("name") == "kite_sim_ros"
    assert root.find("export/build_type").text == "ament_python"
    depends = {e.text for e in root.findall("exec_depend")}
    assert {"rclpy", "std_msgs", "geometry_msgs", "sensor_msgs", "nav_msgs", "visualization_msgs",
            "diagnostic_msgs", "std_srvs", "rosgraph_msgs", "python3-numpy",
            "python3-scipy"} <= depends
    assert "python3-pytest" in {e.text for e in root.findall("test_depend")}


def test_colcon_finds_the_executables_and_the_resource_marker():
    cfg = configparser.ConfigParser()
    cfg.read(ROOT / "setup.cfg")
    assert cfg["develop"]["script_dir"] == "$base/lib/kite_sim_ros"
    assert cfg["install"]["install_scripts"] == "$base/lib/kite_sim_ros"
    assert (ROOT / "resource" / "kite_sim_ros").is_file()


def test_config_directory_is_found_and_holds_both_kites():
    kites = config_dir() / "kites"
    assert {"ap2.yaml", "sgs136.yaml", "ap2.txt", "sgs136.txt"} <= {p.name for p in kites.iterdir()}
