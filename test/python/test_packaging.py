"""package.xml, scripts/debian-packages.txt and CMakeLists.txt agree: every package.xml key is
provided by a Debian package of the one list (its `# rosdep: KEY` annotation) and every
annotation names a package.xml key; every catkin component is declared and used; every ROS
package that the C++ includes or the Python imports is declared."""
import os
import re
import xml.etree.ElementTree as ET

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

# ROS packages whose headers or Python modules the code may use, and how they appear.
ROS_PACKAGES = {"roscpp", "rospy", "rosbag", "rosgraph_msgs", "std_msgs", "std_srvs",
                "geometry_msgs", "sensor_msgs", "nav_msgs", "visualization_msgs",
                "diagnostic_msgs", "tf2_ros", "tf2_msgs", "nodelet", "pluginlib",
                "pcl_conversions", "dynamic_reconfigure", "topic_tools", "mavros_msgs",
                "actionlib", "actionlib_msgs"}
CPP_PREFIX = {"roscpp": "ros"}


def package_keys():
    root = ET.parse(os.path.join(ROOT, "package.xml")).getroot()
    keys = {}
    for el in root:
        if el.tag.endswith("depend"):
            keys.setdefault(el.text.strip(), set()).add(el.tag)
    return keys


def debian_annotations():
    annotated, packages = {}, []
    with open(os.path.join(ROOT, "scripts", "debian-packages.txt"), encoding="utf-8") as f:
        for line in f:
            name = line.split("#", 1)[0].strip()
            if not name:
                continue
            packages.append(name)
            m = re.search(r"#\s*rosdep:\s*(\S+)", line)
            if m:
                annotated.setdefault(m.group(1), []).append(name)
    return annotated, packages


def catkin_components():
    with open(os.path.join(ROOT, "CMakeLists.txt"), encoding="utf-8") as f:
        cmake = f.read()
    m = re.search(r"set\(QP_ROS_COMPONENTS([^)]*)\)", cmake)
    return set(m.group(1).split())


def sources(exts, tops):
    for top in tops:
        for dirpath, _, names in os.walk(os.path.join(ROOT, top)):
            for n in names:
                if n.endswith(exts):
                    with open(os.path.join(dirpath, n), encoding="utf-8", errors="replace") as f:
                        yield os.path.relpath(os.path.join(dirpath, n), ROOT), f.read()


def used_ros_packages():
    used = {}
    for path, text in sources((".h", ".cpp"), ("include", "src", "test")):
        for pkg in ROS_PACKAGES:
            if re.search(r'#\s*include\s*<%s/' % CPP_PREFIX.get(pkg, pkg), text):
                used.setdefault(pkg, path)
    for path, text in sources((".py",), ("scripts", "test")):
        for pkg in ROS_PACKAGES:
            if re.search(r"^\s*(from|import)\s+%s(\.|\s|$)" % pkg, text, re.M):
                used.setdefault(pkg, path)
    return used


def test_every_package_xml_key_has_a_debian_package():
    annotated, _ = debian_annotations()
    missing = sorted(set(package_keys()) - set(annotated))
    assert not missing, f"package.xml keys without a '# rosdep:' line in debian-packages.txt: {missing}"


def test_every_annotation_is_a_package_xml_key():
    annotated, _ = debian_annotations()
    extra = sorted(set(annotated) - set(package_keys()))
    assert not extra, f"debian-packages.txt annotates keys that package.xml does not declare: {extra}"


def test_debian_list_has_no_duplicates():
    _, packages = debian_annotations()
    dups = sorted({p for p in packages if packages.count(p) > 1})
    assert not dups, f"listed twice: {dups}"


def test_catkin_components_are_declared_and_used():
    keys = package_keys()
    used = used_ros_packages()
    for c in catkin_components():
        assert c in keys, f"find_package(catkin COMPONENTS {c}) is not in package.xml"
        if c in ROS_PACKAGES:
            assert c in used, f"catkin component {c} is never included: drop it"


def test_every_ros_package_used_is_declared():
    keys = package_keys()
    components = catkin_components()
    for pkg, where in used_ros_packages().items():
        assert pkg in keys, f"{where} uses {pkg}, which package.xml does not declare"
        if where.endswith((".h", ".cpp")) and not where.startswith("test/"):
            assert pkg in components, f"{where} includes {pkg}: add it to QP_ROS_COMPONENTS"
