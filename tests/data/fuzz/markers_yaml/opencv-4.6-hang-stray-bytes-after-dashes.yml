%YAML:1.0
---#min_raŸi%Yÿÿÿÿÿÿÿÿÿÿÿ        #- waist
         - knee
     `   - ankle
iu





waistname:min_raŸius_ e