// The Fast DDS QoS of a transport started without a qos_file: what deploy/qos/fastdds.xml says
// (dds_transport_test compares them topic by topic).
#pragma once

#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "beliefguard/transport/transport.hpp"

namespace beliefguard::transport::detail {

eprosima::fastdds::dds::DataWriterQos fastdds_default_writer_qos(Topic t);
eprosima::fastdds::dds::DataReaderQos fastdds_default_reader_qos(Topic t);

}  // namespace beliefguard::transport::detail
