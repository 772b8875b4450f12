#pragma once
// A ROS 2 camera driver's messages (sensor_msgs Image and CameraInfo, as the ros2: source reads them:
// drivers/camera/ros2/camera_topic_types.hpp) as Cyclone
// sees them on the wire: the serialized-type object of each descriptor, taken from a real topic, and the
// serialized payload of a sample (the 4-byte CDR encapsulation header, then the CDR). Shared by fuzz_dds_camera
// (which feeds arbitrary payloads to Cyclone's receive path) and make_camera_corpus (which writes its seeds).
#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <dds/ddsi/ddsi_sertype.h>

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "drivers/dds/dds.hpp"
#include "drivers/dds/domain_lease.hpp"
#include "drivers/camera/ros2/camera_topic_types.hpp"
#include "model/base/error.hpp"

namespace grconv::fuzz {

// One writer and one reader of a generated C type in the same participant (local delivery: no network needed).
class RawWireEndpoint {
 public:
  RawWireEndpoint(const dds::Participant& p, const dds_topic_descriptor_t* descriptor, const std::string& topic)
      : topic_name_(topic), writer_(p, descriptor, topic, dds::QosSpec{}) {
    const dds_entity_t t = dds::check(dds_create_topic(p.get(), descriptor, topic.c_str(), nullptr, nullptr),
                                      "dds_create_topic", topic);
    reader_ = dds::Entity(dds::check(dds_create_reader(p.get(), t, nullptr, nullptr), "dds_create_reader", topic));
    if (!writer_.wait_for_readers(1, std::chrono::seconds(10))) throw Error(topic + ": reader never matched");
  }
  ~RawWireEndpoint() {
    if (sertype_) ddsi_sertype_unref(const_cast<ddsi_sertype*>(sertype_));
  }
  RawWireEndpoint(const RawWireEndpoint&) = delete;
  RawWireEndpoint& operator=(const RawWireEndpoint&) = delete;

  // Writes the sample through Cyclone's serializer and returns the payload a peer would receive.
  std::vector<uint8_t> serialize(const void* sample) {
    writer_.write(sample);
    ddsi_serdata* sd = nullptr;
    dds_sample_info_t info;
    if (dds::check(dds_takecdr(reader_.get(), &sd, 1, &info, 0), "dds_takecdr", topic_name_) != 1 || !sd)
      throw Error(topic_name_ + ": the written sample did not arrive");
    if (!sertype_) sertype_ = ddsi_sertype_ref(sd->type);
    std::vector<uint8_t> bytes(ddsi_serdata_size(sd));
    ddsi_serdata_to_ser(sd, 0, bytes.size(), bytes.data());
    ddsi_serdata_unref(sd);
    return bytes;
  }
  const ddsi_sertype* sertype() const { return sertype_; }

 private:
  std::string topic_name_;
  dds::RawWriter writer_;
  dds::Entity reader_;
  const ddsi_sertype* sertype_ = nullptr;  // our reference, released before the participant goes
};

// Image and CameraInfo, on a DDS domain of their own (a lease: fuzzers side by side never discover each other).
// The sertypes come from writing one default sample of each.
class CameraWireTypes {
 public:
  CameraWireTypes() {
    camera::CameraImage image{};
    camera::CameraInfoSample info{};
    (void)this->image.serialize(&image);
    (void)camera_info.serialize(&info);
  }

 private:
  dds::DomainLease lease_;
  dds::Participant participant_{lease_.id()};

 public:
  RawWireEndpoint image{participant_, camera::ros_image_type(), "rt/grconv_fuzz/image"};
  RawWireEndpoint camera_info{participant_, camera::ros_camera_info_type(), "rt/grconv_fuzz/camera_info"};
};

}  // namespace grconv::fuzz
