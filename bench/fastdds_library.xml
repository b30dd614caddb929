<?xml version="1.0" encoding="UTF-8"?>
<!-- Fast DDS library settings of step_latency_bench alone (FASTRTPS_DEFAULT_PROFILES_FILE, not passed on to the
     services). The bench holds four Fast DDS participants in one process (the world and three agents); with
     intraprocess delivery, Fast DDS 2.9 now and then deadlocks delivering one participant's liveliness message
     to another (WLP → PDP mutex) while a participant is created or deleted. Off, they talk over UDP, as the
     separate processes they stand for do. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <library_settings>
    <intraprocess_delivery>OFF</intraprocess_delivery>
  </library_settings>
</dds>
