<?xml version="1.0" encoding="UTF-8"?>
<!-- Fast DDS library settings for programs that hold several Fast DDS participants in one process: the step
     latency bench (the world and three agents) and the DDS transport tests (FASTRTPS_DEFAULT_PROFILES_FILE; the
     services run one participant per process and do not use it). With intraprocess delivery, Fast DDS 2.9 now and
     then deadlocks delivering one participant's samples or liveliness message to another (StatefulWriter::
     deliver_sample_to_intraprocesses → StatefulReader mutex; WLP → PDP mutex) while a participant or writer is
     created or deleted. Off, they talk over UDP, as the separate processes they stand for do. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <library_settings>
    <intraprocess_delivery>OFF</intraprocess_delivery>
  </library_settings>
</dds>
