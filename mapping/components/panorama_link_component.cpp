// The panoramas over a link of limited bandwidth (robot to base station), as image_transport's
// compressed transport does for images: a sender on the robot, a receiver on the base station.
//
// vantage::mapping::PanoramaLinkSender (node name panorama_link): subscribes `panorama`
// (vantage_msgs/Panorama, reliable) and publishes each one on `panorama/compressed`
// (vantage_msgs/CompressedPanorama: lossless PNG, png_level), reliable and transient local with
// the last `history` panoramas kept, so that a base station that joins late or comes back after
// its link was cut (and its participant's lease ran out) receives those it missed. DDS sends a
// returning peer the whole history again; the receiver takes each panorama once.
//
// vantage::mapping::PanoramaLinkReceiver (node name panorama_link): subscribes
// `panorama/compressed` with the same QoS, takes each capture_id once (a history resent after a
// reconnection repeats panoramas already received), publishes the panorama decoded on
// `panorama/received` (vantage_msgs/Panorama, reliable; the base station's consumers read it
// there, remapped, so that no raw panorama crosses the link), and writes it into
// output_directory as panorama_<capture_id>.json, _rgb.png and _depth.png, as the capture does
// in a single-process mission ("" = no files).

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <set>
#include <string>

#include <vantage/base/options.hpp>
#include <vantage/component.hpp>
#include <vantage/mapping/convert/panorama.hpp>
#include <vantage/mapping/panorama_io.hpp>
#include <vantage/option_binding.hpp>
#include <vantage/qos.hpp>

#include <vantage_msgs/msg/compressed_panorama.hpp>
#include <vantage_msgs/msg/panorama.hpp>

namespace vantage::mapping {

namespace {

struct LinkOptions {
  std::int64_t history = 4;
  std::int64_t png_level = 1;
  std::string output_directory;

  static const options::Schema<LinkOptions>& schema() {
    using O = LinkOptions;
    static const options::Schema<O> s = [] {
      options::Schema<O> s;
      s.add("history", &O::history, {1, 1000}, "",
            "Compressed panoramas kept for a peer that joins late or comes back (a capture "
            "takes about 25 s: a cut of 30 s misses at most 2); all of them are sent again "
            "when a peer comes back")
          .read_only()
          .add("png_level", &O::png_level, {0, 9}, "",
               "PNG compression, 0 (fastest) to 9 (smallest); the sender's")
          .add("output_directory", &O::output_directory,
               "Folder for the received panoramas' files (the receiver's); \"\" = none");
      return s;
    }();
    return s;
  }
};

QoS link_qos(std::int64_t history) {
  return QoS{}.reliable().transient_local().keep_last(static_cast<std::size_t>(history));
}

}  // namespace

class PanoramaLinkSender : public Node {
 public:
  explicit PanoramaLinkSender(const NodeOptions& options) : Node("panorama_link", options) {
    options_ = vantage::bind(*this, "", LinkOptions::schema());
    if (!options_) return;
    const LinkOptions o = options_->get();
    publisher_ = create_publisher<vantage_msgs::msg::CompressedPanorama>("panorama/compressed",
                                                                         link_qos(o.history));
    subscription_ = create_subscription<vantage_msgs::msg::Panorama>(
        "panorama", QoS{}.reliable().keep_last(4),
        [this](const vantage_msgs::msg::Panorama& m) { on_panorama(m); });
    logger().info("panoramas to {} as PNG (level {}), the last {} kept for late peers",
                  publisher_->topic(), o.png_level, o.history);
  }

 private:
  void on_panorama(const vantage_msgs::msg::Panorama& msg) {
    auto panorama = convert::from_message(msg);
    if (!panorama) {
      logger().error("panorama {} not sent: {}", msg.capture_id(), panorama.error().message);
      return;
    }
    const auto level = static_cast<int>(options_->get().png_level);
    auto compressed = convert::to_compressed_message(*panorama, msg.capture_id(), level);
    if (!compressed) {
      logger().error("panorama {} not sent: {}", msg.capture_id(), compressed.error().message);
      return;
    }
    const std::size_t raw = msg.rgb().data().size() + msg.depth().data().size();
    const std::size_t sent = compressed->rgb().data().size() + compressed->depth().data().size();
    publisher_->publish(std::move(*compressed));
    logger().info("panorama {}: {} bytes of images as {} bytes of PNG ({:.1f}x)",
                  msg.capture_id(), raw, sent,
                  sent > 0 ? static_cast<double>(raw) / static_cast<double>(sent) : 0.0);
  }

  std::optional<BoundOptions<LinkOptions>> options_;
  std::shared_ptr<Publisher<vantage_msgs::msg::CompressedPanorama>> publisher_;
  std::shared_ptr<Subscription<vantage_msgs::msg::Panorama>> subscription_;
};

class PanoramaLinkReceiver : public Node {
 public:
  explicit PanoramaLinkReceiver(const NodeOptions& options) : Node("panorama_link", options) {
    const auto bound = vantage::bind(*this, "", LinkOptions::schema());
    if (!bound) return;
    const LinkOptions o = bound->get();
    output_directory_ = o.output_directory;
    publisher_ = create_publisher<vantage_msgs::msg::Panorama>("panorama/received",
                                                               QoS{}.reliable().keep_last(4));
    subscription_ = create_subscription<vantage_msgs::msg::CompressedPanorama>(
        "panorama/compressed", link_qos(o.history),
        [this](const vantage_msgs::msg::CompressedPanorama& m) { on_compressed(m); });
    logger().info("panoramas from {} to {}, files {}", subscription_->topic(),
                  publisher_->topic(),
                  output_directory_.empty() ? "off" : output_directory_.string());
  }

 private:
  void on_compressed(const vantage_msgs::msg::CompressedPanorama& msg) {
    if (!received_.insert(msg.capture_id()).second) {
      logger().debug("panorama {} again (resent history): ignored", msg.capture_id());
      return;
    }
    auto panorama = convert::from_message(msg);
    if (!panorama) {
      logger().error("panorama {} dropped: {}", msg.capture_id(), panorama.error().message);
      return;
    }
    auto message = convert::to_message(*panorama, msg.capture_id());
    if (!message) {
      logger().error("panorama {} dropped: {}", msg.capture_id(), message.error().message);
      return;
    }
    publisher_->publish(std::move(*message));
    if (output_directory_.empty()) return;
    std::error_code ec;
    std::filesystem::create_directories(output_directory_, ec);
    auto saved = save_panorama(
        *panorama, output_directory_ / fmt::format("panorama_{:04d}", msg.capture_id()));
    if (!saved) logger().error("panorama {}: {}", msg.capture_id(), saved.error().message);
  }

  std::filesystem::path output_directory_;
  std::set<std::uint64_t> received_;
  std::shared_ptr<Publisher<vantage_msgs::msg::Panorama>> publisher_;
  std::shared_ptr<Subscription<vantage_msgs::msg::CompressedPanorama>> subscription_;
};

}  // namespace vantage::mapping

VANTAGE_REGISTER_COMPONENT(vantage::mapping::PanoramaLinkSender)
VANTAGE_REGISTER_COMPONENT(vantage::mapping::PanoramaLinkReceiver)
