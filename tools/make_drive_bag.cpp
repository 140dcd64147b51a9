// navee-drive-bag: a drive of `navee drive`'s files (route JSON, trajectory CSV, frames CSV) recorded as a
// rosbag2 file with Autoware's topics (.db3 or .mcap), so that the bag and live paths can be run on it.
//
//   navee-drive-bag --route R.json --trajectory T.csv --frames F.csv --out drive.mcap [--compressed]

#include <navee/autoware/bag_record.hpp>
#include <navee/core/error.hpp>
#include <navee/nav/route_io.hpp>
#include <navee/nav/trajectory.hpp>
#include <navee/runtime/drive_io.hpp>

#include <CLI/CLI.hpp>

#include <cstdio>

int main(int argc, char** argv) {
  CLI::App app{"record a navee drive as a rosbag2 file with Autoware's topics"};
  std::string route, trajectory, frames, out, format = "auto", compression = "none", camera, autoware_msgs = "1.12.0";
  bool compressed = false, vector_map = false;
  app.add_option("--route", route, "route JSON (navee nav route)")->required()->check(CLI::ExistingFile);
  app.add_option("--trajectory", trajectory, "poses CSV t,x,y,yaw[,speed]")->required()->check(CLI::ExistingFile);
  app.add_option("--frames", frames, "frames CSV t,image[,camera[,rois]]")->required()->check(CLI::ExistingFile);
  app.add_option("--out,-o", out, "bag file (.db3 or .mcap)")->required();
  app.add_option("--format", format, "auto (from the extension) | db3 | mcap")->capture_default_str();
  app.add_option("--compression", compression, "MCAP chunk compression: none | zstd | lz4")->capture_default_str();
  app.add_option("--camera-topic", camera, "camera topic (default /sensing/camera/traffic_light/image_raw)");
  app.add_flag("--compressed", compressed, "camera as sensor_msgs/CompressedImage (the frame files' bytes) on <topic>/compressed");
  app.add_flag("--vector-map", vector_map, "also a LaneletMapBin on /map/vector_map (the map-loaded signal; no payload)");
  app.add_option("--autoware-msgs", autoware_msgs, "autoware_msgs release to write")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    navee::autoware::BagRecordOptions o;
    const std::string ext = std::filesystem::path(out).extension().string();
    if (format == "db3" || (format == "auto" && ext == ".db3")) o.format = navee::ros::BagFormat::sqlite3;
    else if (format == "mcap" || (format == "auto" && ext == ".mcap")) o.format = navee::ros::BagFormat::mcap;
    else navee::fail("--format {} with --out {}: expected db3 or mcap (or a .db3/.mcap file name)", format, out);
    if (compression == "zstd") o.compression = navee::ros::BagCompression::zstd;
    else if (compression == "lz4") o.compression = navee::ros::BagCompression::lz4;
    else if (compression != "none") navee::fail("--compression {}: expected none, zstd or lz4", compression);
    if (!camera.empty()) o.topics.camera = camera;
    o.topics.compressed = compressed;
    o.with_vector_map = vector_map;
    o.messages.autoware = navee::ros::AutowareMsgsVersion::parse(autoware_msgs);
    navee::runtime::DriveInput d;
    d.route = navee::nav::load_route_json(route).lanelets;
    d.poses = navee::nav::load_trajectory_csv(trajectory);
    d.frames = navee::runtime::load_frames_csv(frames);
    if (!d.poses.empty()) o.route_t_s = d.poses.front().t_s;
    navee::autoware::record_drive_bag(d, out, o);
    std::printf("%s: route, %zu poses, %zu frames on %s\n", out.c_str(), d.poses.size(), d.frames.size(),
                o.topics.camera_topic().c_str());
  } catch (const navee::Error& e) {
    std::fprintf(stderr, "navee-drive-bag: %s\n", e.what());
    return 1;
  }
  return 0;
}
